"""Assessment: from a passage to the numbers that standards judge (DIN 4150-2, FTA, NS 8176,
SBR guideline B, BS 6472-1).

* :func:`kb_f`, :func:`kb_fmax`, :class:`KBFRunning` — DIN 4150-2 / DIN 45669-1 KB_F(t), its
  maximum, and the same as a stream with a small state (for the FMU);
* :func:`vdb`, :func:`vdb_max` — the FTA velocity level L_v(t) in VdB re 1 µin/s (1 s window);
* :func:`v_w`, :func:`v_w_max` — the ISO 2631-2 W_m-weighted slow velocity of NS 8176;
* :func:`kb_fti`, :func:`kb_ftm`, :func:`kb_ftr`, :func:`din_verdict`,
  :func:`statistical_maximum` — the DIN 4150-2 evaluation and NS 8176's v_w,95;
* :func:`v_eff`, :func:`v_eff_max`, :func:`v_per`, :func:`sbr_verdict` — SBR guideline B's
  V_eff(t) (the KB weighting and running rms of DIN 4150-2), V_eff,max, V_per and its rule;
* :func:`wb_weighting`, :func:`wb_response`, :func:`a_w`, :func:`vdv`, :func:`vdv_period`,
  :func:`evdv` — BS 6472-1's W_b weighting, the vibration dose value and its estimate;
* :func:`read_timetable`, :class:`Timetable` — trains by the hour, from which every standard's
  period counts are summed;
* :func:`load_criteria` — the guide values in ``models/criteria/*.toml``;
* :func:`passage_assessment` — one :func:`railvib.passage_signal` per seed, their statistics
  and verdicts; :func:`floor_ground_kb` — KB_Fmax of a floor against the ground's.

The modules' docstrings give the definitions and the sources they were checked against.
"""

from ._criteria import DinCriteria, FtaCriteria, GuideValues, NsCriteria, load_criteria
from ._criteria_sbr_bs6472 import BsCriteria, SbrCriteria, SbrLimits
from ._evaluation import DinVerdict, din_verdict, kb_fti, kb_ftm, kb_ftr, statistical_maximum
from ._filters import (
    KB_BAND,
    KB_CORNER,
    KB_TIME_CONSTANT,
    VDB_REFERENCE,
    WM_CORNER,
    KBFRunning,
    kb_f,
    kb_fmax,
    kb_weighting,
    v_w,
    v_w_max,
    vdb,
    vdb_max,
)
from ._passages import PassageAssessment, floor_ground_kb, passage_assessment
from ._sbr import SbrVerdict, sbr_verdict, v_eff, v_eff_max, v_per
from ._traffic import Timetable, read_timetable
from ._vdv import a_w, evdv, vdv, vdv_period, wb_response, wb_weighting
from ._verdicts import Verdict

__all__ = [
    "KB_BAND",
    "KB_CORNER",
    "KB_TIME_CONSTANT",
    "VDB_REFERENCE",
    "WM_CORNER",
    "BsCriteria",
    "DinCriteria",
    "DinVerdict",
    "FtaCriteria",
    "GuideValues",
    "KBFRunning",
    "NsCriteria",
    "PassageAssessment",
    "SbrCriteria",
    "SbrLimits",
    "SbrVerdict",
    "Timetable",
    "Verdict",
    "a_w",
    "din_verdict",
    "evdv",
    "floor_ground_kb",
    "kb_f",
    "kb_fmax",
    "kb_ftm",
    "kb_ftr",
    "kb_fti",
    "kb_weighting",
    "load_criteria",
    "passage_assessment",
    "read_timetable",
    "sbr_verdict",
    "statistical_maximum",
    "v_eff",
    "v_eff_max",
    "v_per",
    "v_w",
    "v_w_max",
    "vdb",
    "vdb_max",
    "vdv",
    "vdv_period",
    "wb_response",
    "wb_weighting",
]
