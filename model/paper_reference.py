"""The paper's published figures (Tables 3 and 4), the one copy the tests and tools compare with.

Each scenario of sections 5.1 and 5.2 has three rows: the paper's simulation with one effect at zero
("without": the ``full`` model with that effect's parameter at zero, as the brief reads it), the
paper's full-model simulation ("full") and the experiment. Values are as printed; a row gives only
the indexes the paper prints for it.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Row:
    label: str
    withs: tuple[str, ...] | None   # the `--with` overrides that make the row's model; None: measured
    values: dict[str, float]


TABLES: dict[str, tuple[str, dict[str, Row]]] = {
    "paper-5.1-triangular-load": ("Table 3 (5.1)", {
        "without": Row("without load-path nonlinear compliance", ("load_path_backlash:b_pb_mm=0",),
                       {"E_vmax_pct": 14.8, "E_vmean_pct": 0.00}),
        "full": Row("full model", (), {"t_bf_l_s": 9.360, "t_fb_l_s": 1.116, "I_mo_A": 3.41, "I_ma_A": 4.35,
                                       "E_vmax_pct": 31.8, "E_vmean_pct": 0.00}),
        "experiment": Row("experiment", None, {"I_mo_A": 2.75, "I_ma_A": 3.75, "E_vmax_pct": 29.9, "E_vmean_pct": 0.19}),
    }),
    "paper-5.2-triangular-speed": ("Table 4 (5.2)", {
        "without": Row("without no-back rotary backlash", ("noback_rotary_backlash:clearance_deg=0",),
                       {"t_bf_l_s": 0.688, "t_fb_l_s": 12.414, "I_mo_A": -4.98, "I_ma_A": 6.38, "E_vmax_pct": 4.81,
                        "E_vmean_pct": 0.02}),
        "full": Row("full model", (), {"t_bf_l_s": 0.688, "t_fb_l_s": 12.818, "I_mo_A": -4.98, "I_ma_A": 6.23,
                                       "E_vmax_pct": 8.08, "E_vmean_pct": 0.02}),
        "experiment": Row("experiment", None, {"I_mo_A": -4.5, "I_ma_A": 7.01, "E_vmax_pct": 7.85, "E_vmean_pct": 0.01}),
    }),
}


def row(case_id: str, which: str) -> Row:
    """One row ('without', 'full', 'experiment') of the table of a paper case."""
    return TABLES[case_id][1][which]


def value(case_id: str, which: str, index: str) -> float:
    return row(case_id, which).values[index]
