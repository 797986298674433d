# A default circuit (format: configs/tracks/README.md).
#
# In the spirit of Nutts Corner (Antrim; thesis 6.1, 7.3.2): a short clockwise club circuit with a slow
# hairpin (minimum speed just under 14 m/s, 4.8), esses, a left kink, three medium right-handers. The
# layout is invented, not surveyed. With configs/rider.yaml the planned lap is about 38.8 s
# (thesis laps 38.508 s and 38.015 s, 6.1). Flat by default; the profile 'nutts_8m' (8 m of elevation
# change with some abrupt gradient changes, like the real circuit, 7.3.2, Fig. 7.9) is applied by the
# road_grade effect (motobs simulate --effect road_grade:profile=nutts_8m).
# The two 'auto' straights are solved by the loader so that the circuit closes exactly.
name: nutts_like
description: Nutts-Corner-like club circuit, clockwise, ~1.09 km, lap ~39 s (invented layout)
gps_origin: {lat_deg: 54.6325, lon_deg: -6.1495, alt_m: 120.0}   # near Nutts Corner, Co. Antrim (WGS84)
start: {x_m: 0.0, y_m: 0.0, heading_deg: -90.0}                  # local ENU; on the line, heading south
width_m: 10.0
start_finish_s_m: 0.0
closure_tolerance: {position_m: 0.05, heading_deg: 0.05}
elevation: flat
elevation_profiles:
  nutts_8m:                      # invented, 8.0 m range (thesis 7.3.2: "approximately eight metres")
    s_m: [0, 80, 160, 232, 300, 330, 420, 480, 560, 650, 700, 760, 850, 930, 1010]
    z_m: [0.0, 1.5, 3.5, 4.5, 4.3, 3.0, 0.5, -1.0, -2.5, -3.5, -3.3, -2.0, 0.5, 1.5, 0.8]
segments:
  - {type: straight, length_m: auto, label: start/finish straight}
  - {type: clothoid, length_m: 20, turn: left, end_radius_m: 45, label: T1-T2 esses entry}
  - {type: arc, radius_m: 45, angle_deg: 17.7183, turn: left, label: esses left}
  - {type: clothoid, length_m: 30, turn: right, end_radius_m: 45, label: esses flick}
  - {type: arc, radius_m: 45, angle_deg: 17.7183, turn: right, label: esses right}
  - {type: clothoid, length_m: 20, label: esses exit}
  - {type: straight, length_m: 90, label: esses exit straight}
  - {type: clothoid, length_m: 18, turn: right, end_radius_m: 17, label: T3 hairpin entry}
  - {type: arc, radius_m: 17, angle_deg: 119.3339, turn: right, label: T3 hairpin}
  - {type: clothoid, length_m: 18, label: T3 hairpin exit}
  - {type: straight, length_m: 110, label: hairpin exit straight}
  - {type: clothoid, length_m: 25, turn: left, end_radius_m: 55, label: T4 kink entry}
  - {type: arc, radius_m: 55, angle_deg: 3.9565, turn: left, label: T4 kink}
  - {type: clothoid, length_m: 25, label: T4 kink exit}
  - {type: straight, length_m: 190, label: top straight}
  - {type: clothoid, length_m: 20, turn: right, end_radius_m: 38, label: T5 entry}
  - {type: arc, radius_m: 38, angle_deg: 29.8443, turn: right, label: T5}
  - {type: clothoid, length_m: 20, label: T5 exit}
  - {type: straight, length_m: 60, label: short straight}
  - {type: clothoid, length_m: 15, turn: right, end_radius_m: 30, label: T6 entry}
  - {type: arc, radius_m: 30, angle_deg: 31.3521, turn: right, label: T6}
  - {type: clothoid, length_m: 15, label: T6 exit}
  - {type: straight, length_m: auto, label: T7 entry link}
  - {type: clothoid, length_m: 25, turn: right, end_radius_m: 30, label: T7 entry}
  - {type: arc, radius_m: 30, angle_deg: 42.2535, turn: right, label: T7}
  - {type: clothoid, length_m: 25, label: T7 exit}
