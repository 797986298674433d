"""The thesis's root-locus linearisation (7.8: tyre forces regressed on roll only) as a force law."""
import math

import numpy as np

from observer.analysis.thesis_kin import REGRESSED, ThesisKinLaw, steady_tyre_inputs
from observer.analysis.steady_turn import SteadyTurnSolver
from observer.model import kane
from observer.model.linearise import ReducedModel, modes


def test_regressed_forces_match_the_steady_turn_at_the_operating_point(bike):
    roll0 = math.radians(30.0)
    law = ThesisKinLaw(bike.params, 30.0, roll0, inner=bike.law)
    st = SteadyTurnSolver(bike.model).sweep([30.0], roll0)[0]
    q, u, _ = bike.model.unpack(st.xr)
    kin = kane.evaluate_all(q, u, bike.params).kin
    u_in, _ = law.inputs_and_rates(q, u, kin, np.zeros(0))
    assert np.allclose(u_in[list(REGRESSED)], steady_tyre_inputs(bike.model, st), atol=1e-6)
    assert law.slope[1] < 0          # more roll (right) -> more front Fy to the right (ISO-W -)


def test_roll_only_tyres_have_no_upright_weave_or_wobble(bike):
    """Without slip dependence the upright lateral modes lose their tyre coupling: the literal 7.8 Kin
    names no weave and no wobble (the exact Jacobian does: tests/analysis/test_root_locus.py)."""
    law = ThesisKinLaw(bike.params, 20.0, 0.0, inner=bike.law)
    res = modes(bike.params, law, 20.0, 0.0)
    assert "weave" not in res["named"] and "wobble" not in res["named"]
    assert "wheel_hop" in res["named"]
