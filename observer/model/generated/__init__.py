"""Generated code (tools/gen_eom.py). Checked in; no sympy at run time."""
