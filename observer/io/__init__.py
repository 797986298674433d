"""Foundation I/O: channel list, measured-log CSV, DBC codec, CAN replay/decode, daemon, MCAP.

Data flow (ARCHITECTURE.md, section "observer/io"):
``csvlog`` (800 Hz CSV) -> ``replay`` (logger frames, ``dbc``) -> python-can bus -> ``assembly``
(one Sample per tick) -> ``daemon`` (observer core, output frames, ``mcap_log``); ``decode`` turns a
frame log back into the CSV.
"""
