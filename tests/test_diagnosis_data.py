"""Measured-data input checks and the statistical building blocks of diagnosis (fast, no fits)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from thsa_verify.verification.cli.app import main
from thsa_verify.verification.diagnosis import decision as D
from thsa_verify.verification.diagnosis.candidates import candidates
from thsa_verify.verification.diagnosis.data import Measured, read_measured
from thsa_verify.verification.diagnosis.excitation import add_sensor_noise, excitation_case
from thsa_verify.verification.diagnosis.noise import coloured_model
from thsa_verify.verification.diagnosis.replay import LOAD_BANDWIDTH_HZ, breakpoints, replayed_load, scenario_for
from thsa_verify.verification.diagnosis.residuals import windows
from thsa_verify.verification.errors import InputError
from thsa_verify.model.params import resolve
from thsa_verify.model.profiles import sample

HEADER = "time_s,speed_cmd_mm_s,load_force_N,trim_speed_mm_s,motor_current_A"


def _csv(tmp_path, rows: list[str], header: str = HEADER, meta: str = "# source: rig 3\n"):
    p = tmp_path / "rig.csv"
    p.write_text(meta + header + "\n" + "\n".join(rows) + "\n")
    return p


def _good_rows(n: int = 300) -> list[str]:
    return [f"{i * 0.001:.3f},{5.0},{1000.0},{4.9},{1.0}" for i in range(n)]


def test_reads_metadata_and_starts_the_time_base_at_zero(tmp_path):
    rows = [f"{10 + i * 0.001:.3f},5,1000,4.9,1.0" for i in range(300)]
    m = read_measured(_csv(tmp_path, rows))
    assert m.metadata == {"source": "rig 3"}
    assert m.t[0] == 0.0 and m.t_offset_s == pytest.approx(10.0)
    assert m.dt == pytest.approx(0.001)
    assert set(m.channels) == {"speed_cmd_mm_s", "load_force_N", "trim_speed_mm_s", "motor_current_A"}


@pytest.mark.parametrize("mutate, line, column, words", [
    (lambda h, r: (h.replace(",motor_current_A", ""), [x.rsplit(",", 1)[0] for x in r]), 2, "motor_current_A", "missing"),
    (lambda h, r: (h, r[:10] + ["0.010,5,nan,4.9,1.0"] + r[11:]), 13, "load_force_N", "NaN"),
    (lambda h, r: (h, r[:20] + ["0.005,5,1000,4.9,1.0"] + r[21:]), 23, "time_s", "does not increase"),
    (lambda h, r: (h, r[:30] + ["0.0305,5,1000,4.9,1.0"] + r[31:]), 33, "time_s", "irregular"),
    (lambda h, r: (h, r[:40] + ["0.040,5,1000,4.9,2500"] + r[41:]), 43, "motor_current_A", "unit"),
    (lambda h, r: (h, r[:50] + ["0.050,5,1000,4.9,abc"] + r[51:]), 53, "motor_current_A", "not a number"),
    (lambda h, r: (h.replace("load_force_N", "load_force_kN"), r), 2, "load_force_kN", "unit"),
])
def test_bad_measured_data_names_file_line_and_column(tmp_path, mutate, line, column, words):
    header, rows = mutate(HEADER, _good_rows())
    p = _csv(tmp_path, rows, header)
    with pytest.raises(InputError) as exc:
        read_measured(p)
    msg = str(exc.value)
    assert msg.startswith(f"{p}:{line}: field '{column}'"), msg
    assert words in msg


def test_cli_rejects_bad_data_with_one_line_and_exit_2(tmp_path, capsys):
    rows = _good_rows()
    rows[5] = "0.005,5,1000,,1.0"
    p = _csv(tmp_path, rows)
    assert main(["diagnose", str(p), "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{p}:8" in err[0] and "trim_speed_mm_s" in err[0]


def test_cli_rejects_unknown_candidate_and_unknown_baseline(tmp_path, capsys):
    p = _csv(tmp_path, _good_rows())
    assert main(["diagnose", str(p), "--effects", "noback_rotary_backlesh"]) == 2
    assert "did you mean 'noback_rotary_backlash'" in capsys.readouterr().err
    assert main(["diagnose", str(p), "--baseline", "fullest"]) == 2
    assert "--baseline" in capsys.readouterr().err
    for bad in ("-5", "nan", "inf", "0.2", "500"):   # (500 Hz: the record's Nyquist frequency at 1 kHz)
        assert main(["diagnose", str(p), "--load-bandwidth", bad]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "--load-bandwidth" in err[0], err


def test_replayed_inputs_keep_only_the_breakpoints_of_piecewise_linear_signals():
    t = np.arange(0, 10.0, 0.001)
    y = np.interp(t, [0, 1, 4, 4.5, 10], [0, 12, 12, -3, -3])
    idx = breakpoints(t, y, 1e-6)
    assert len(idx) <= 8
    assert np.max(np.abs(np.interp(t, t[idx], y[idx]) - y)) <= 1e-6
    noisy = y + np.random.default_rng(0).normal(0, 0.05, t.size)
    idx = breakpoints(t, noisy, 1e-4)
    assert np.max(np.abs(np.interp(t, t[idx], noisy[idx]) - noisy)) <= 1e-4


def test_the_replayed_load_is_the_record_without_the_load_cells_noise_and_without_a_delay():
    # a load held, reversed on a 1.2 s ramp, held: what a load actuator applies, plus 20 N of cell noise
    t = np.arange(0, 25.0, 0.001)
    applied = np.interp(t, [0, 10.0, 11.2, 25.0], [20000.0, 20000.0, -20000.0, -20000.0])
    rec = Measured("rig.csv", t, {"speed_cmd_mm_s": np.zeros_like(t),
                                  "load_force_N": applied + np.random.default_rng(3).normal(0.0, 20.0, t.size)})
    y = replayed_load(rec, LOAD_BANDWIDTH_HZ)
    err = y - applied
    corners = (np.abs(t - 10.0) < 0.15) | (np.abs(t - 11.2) < 0.15)
    assert np.sqrt(np.mean(err[~corners] ** 2)) < 6.0          # the cell's 20 N: 4-5 N left within 10 Hz
    assert np.max(np.abs(err[:200])) < 25.0 and np.max(np.abs(err[-200:])) < 25.0   # ends not pulled to a pad
    # zero phase: the zero crossing (where a load-path backlash is crossed) stays where it was applied
    z = t[np.flatnonzero(np.diff(np.sign(y)))]
    assert z.size == 1 and abs(z[0] - 10.6) < 1e-3
    # the scenario replays the filtered load; no bandwidth (or one at Nyquist) replays the record as it is
    pts = np.array(scenario_for(rec, None, LOAD_BANDWIDTH_HZ).load["points"])
    assert np.max(np.abs(np.interp(t, pts[:, 0], pts[:, 1]) - y)) < 1.0
    default = np.array(scenario_for(rec).load["points"])     # the default: filtered
    assert np.max(np.abs(np.interp(t, default[:, 0], default[:, 1]) - y)) < 1.0
    raw = np.array(scenario_for(rec, None, None).load["points"])     # --load-bandwidth 0: the record as it is
    assert np.max(np.abs(np.interp(t, raw[:, 0], raw[:, 1]) - rec["load_force_N"])) < 1.0
    assert np.array_equal(replayed_load(rec, None), rec["load_force_N"])
    assert np.array_equal(replayed_load(rec, 500.0), rec["load_force_N"])
    assert not np.allclose(replayed_load(rec, 5.0), replayed_load(rec, 20.0))   # one filtered load per bandwidth


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_excitation_cases_reach_every_operating_phase(seed):
    raw = excitation_case(seed, 10.0)
    t = np.arange(0, raw["duration_s"], 0.001)
    v = sample(raw["command"], t)
    f = sample(raw["load"], t)

    w = windows(Measured("x", t, {"speed_cmd_mm_s": v, "load_force_N": f}))
    for name in ("speed_reversal", "load_reversal", "aiding_high_load", "opposing_high_load", "low_speed", "steady"):
        assert w[name].any(), name
    for up in (v > 1, v < -1):
        for tension in (f > 1000, f < -1000):
            assert np.any(up & tension)


def test_whitening_turns_correlated_sensor_noise_into_unit_white_noise():
    rng = np.random.default_rng(5)
    n = 20000
    cols = add_sensor_noise({"trim_speed_mm_s": np.zeros(n), "motor_current_A": np.zeros(n)},
                            {"trim_speed_mm_s": 0.02, "motor_current_A": 0.05}, rng,
                            {"trim_speed_mm_s": (0.05, 0.95), "motor_current_A": (0.03, 0.9)})
    res = np.vstack([cols["trim_speed_mm_s"], cols["motor_current_A"]])
    nm = coloured_model(res, res + 10.0, high_pass_first=False)  # a final residual: noise alone
    w = nm.stack(res)
    assert np.std(w) == pytest.approx(1.0, abs=0.05)
    for part in (w[:n], w[n:]):
        for lag in (1, 2, 10):
            assert abs(float(np.corrcoef(part[lag:], part[:-lag])[0, 1])) < 0.03
    assert nm.marginal_sigma("trim_speed_mm_s") == pytest.approx(math.hypot(0.02, 0.05), rel=0.1)
    # Before the model is known, the AR model sees the noise above a 0.15 s high-pass only: most of a
    # 20 ms-correlated part, none of a slow model error.
    hp = coloured_model(res, res + 10.0)
    assert 0.7 * math.hypot(0.02, 0.05) < hp.marginal_sigma("trim_speed_mm_s") <= 1.05 * math.hypot(0.02, 0.05)
    t = np.arange(n) * 0.001
    drift = res + np.vstack([0.5 * np.sin(2 * np.pi * 0.3 * t), np.zeros(n)])  # slow model error
    assert coloured_model(drift, drift + 10.0).marginal_sigma("trim_speed_mm_s") < 1.05 * math.hypot(0.02, 0.05)


def test_null_statistic_of_a_single_direction_is_a_chi_square_minus_the_bic_penalty():
    rng = np.random.default_rng(1)
    N = 4000
    u = rng.normal(size=N)
    u /= np.linalg.norm(u)
    # a fine one-sided profile grid along one effect direction: the best point's gain is (eps.u)^2 when eps.u > 0
    gs = D.GridStats(d=np.array([a * u for a in np.linspace(0.02, 4.0, 200)]), Q=None, Q0=None, ssr=np.zeros(200), ssr0=0.0)
    null = D.null_statistics([gs], [1], N, rng, n_rep=2000)[0] + math.log(N)
    assert np.mean(null < 1e-9) > 0.4  # half the draws point away from the effect: gain 0
    assert np.quantile(null, 0.95) == pytest.approx(2.71, abs=0.6)  # one-sided chi2_1 (mixture) quantile


def test_blocked_cross_validation_rewards_a_real_effect_and_not_a_noise_fit():
    rng = np.random.default_rng(2)
    n = 5000
    blocks = D.block_ids(n, 1, 0.001)
    effect = np.where((np.arange(n) % 1000) < 200, 1.0, 0.0)
    noise = rng.normal(size=n)
    base = np.sum(D.linear_cv(effect + noise, np.zeros((n, 0)), blocks))
    # the model with the effect's direction as a free parameter, at its fit: the residual is the noise
    fitted = np.sum(D.linear_cv(noise, -effect[:, None], blocks))
    assert 1 - fitted / base > 0.1
    # a free parameter along a direction the data do not contain gains nothing held out
    spurious = rng.normal(size=(n, 3))
    e = noise - spurious @ np.linalg.lstsq(spurious, noise, rcond=None)[0]
    assert 1 - np.sum(D.linear_cv(e, spurious, blocks)) / np.sum(D.linear_cv(noise, np.zeros((n, 0)), blocks)) <= 0.002


def test_block_sandwich_widens_intervals_when_the_residual_is_correlated_in_time():
    rng = np.random.default_rng(4)
    n = 20000
    x = np.linspace(-1, 1, n)
    J = -np.column_stack([np.ones(n), x])
    seg = np.arange(n) // 250
    white = rng.normal(size=n)
    naive, sand = D.block_sandwich(J, white, seg)
    assert sand[0, 0] == pytest.approx(naive[0, 0], rel=0.35)   # white: the sandwich agrees with the naive one
    slow = np.convolve(rng.normal(size=n + 999), np.ones(1000) / np.sqrt(1000), mode="valid")  # 1 s correlation
    naive, sand = D.block_sandwich(J, slow, seg)
    assert sand[0, 0] > 5 * naive[0, 0]


def test_interval_containing_no_effect_or_a_bound_estimate_is_rejected():
    from thsa_verify.verification.diagnosis.calibration import declared

    base = resolve("baseline")
    c = next(c for c in candidates(base) if c.id == "noback_rotary_backlash")
    specs = list(c.params)
    away, excl, _ = D.parameter_checks(c, specs, [4.0], {"clearance_deg": [3.5, 4.5]})
    assert away and excl
    away, excl, reasons = D.parameter_checks(c, specs, [0.4], {"clearance_deg": [-0.2, 1.0]})
    assert not excl and "no-effect" in reasons[0]
    away, excl, _ = D.parameter_checks(c, specs, [19.99], {"clearance_deg": [19.5, 20.4]})
    assert not away
    # a viscous friction the calibration also covers is a discovery only above the calibration's range
    v = next(c for c in candidates(base, calibration=declared(base)) if c.id == "motor_viscous_friction")
    top = v.calibrated_up_to
    assert top == pytest.approx(5e-4) and all(g > top for g in v.params[0].grid)
    _a, excl, reasons = D.parameter_checks(v, list(v.params), [6e-4], {"f_v_Nms_rad": [4e-4, 8e-4]})
    assert not excl and "calibration" in reasons[0]
    _a, excl, _ = D.parameter_checks(v, list(v.params), [1.2e-3], {"f_v_Nms_rad": [1.0e-3, 1.4e-3]})
    assert excl


def test_signature_matches_only_when_the_removed_error_lies_in_the_expected_windows():
    n = 1000
    wins = {k: np.zeros(n, bool) for k in ("speed_reversal", "load_reversal", "low_speed", "steady",
                                           "aiding_high_load", "opposing_high_load")}
    wins["speed_reversal"][100:200] = True
    wins["steady"][300:900] = True
    improvement = np.zeros(n)
    improvement[120:180] = 1.0
    assert D.signature_match(improvement, wins, ("speed_reversal",))["matches"]
    assert not D.signature_match(improvement, wins, ("steady",))["matches"]
    assert D.signature_match(improvement, wins, ("speed_reversal",))["localisable"]


def test_windows_that_cover_most_of_the_record_match_any_gain_and_are_reported_as_not_localising_it():
    n = 1000
    wins = {k: np.zeros(n, bool) for k in ("speed_reversal", "steady")}
    wins["speed_reversal"][:900] = True
    uniform = np.ones(n)
    sig = D.signature_match(uniform, wins, ("speed_reversal",))
    assert sig["matches"] and not sig["localisable"] and sig["time_share"] == pytest.approx(0.9)
    # a gain entirely in the last tenth still fails: the test is weak there, not void
    tail = np.zeros(n)
    tail[900:] = 1.0
    assert not D.signature_match(tail, wins, ("speed_reversal",))["matches"]


def test_diagnosis_report_is_self_contained_and_escapes_what_it_shows():
    from thsa_verify.reports.diagnosis_report import render_diagnosis
    from thsa_verify.verification.diagnosis.calibration import CalEntry
    from thsa_verify.verification.diagnosis.pipeline import TAKEN_OVER, calibration_row, strained

    t = np.arange(0, 2.0, 0.001)
    ch = {"trim_speed_mm_s": np.sin(t), "motor_current_A": np.cos(t), "speed_cmd_mm_s": np.sin(t), "load_force_N": 1e3 * t}
    sig = {c: {w: {"time_share": 0.1, "energy_share": 0.2, "enrichment": 2.0} for w in
               ("speed_reversal", "load_reversal", "aiding_high_load", "opposing_high_load", "low_speed", "steady")}
           for c in ("trim_speed_mm_s", "motor_current_A")}
    white = {c: {"lags_s": [0.0, 0.001], "acf": [1.0, 0.1], "bound_99": 0.05, "acf_outside_fraction": 0.5,
                 "ccf_speed_cmd_mm_s": {"max_abs": 0.1, "at_lag_s": 0.0}, "ccf_load_force_N": {"max_abs": 0.2, "at_lag_s": 0.01}}
             for c in ("trim_speed_mm_s", "motor_current_A")}
    disc = {"signature": sig, "signature_extended": sig, "whiteness": white, "whiteness_extended": white,
            "concentration": {"peak_window_s": [0.5, 0.6], "peak_share": 0.4, "window_s": 0.1},
            "noise": {"motor_current_A": {"marginal_sigma": 0.05, "white_sigma": 0.05, "ar": [0.1]}}}
    entry = {"channels": {"motor_current_A": {"fit_pct": 90.0, "nrmse": 0.1, "max_error": 1.0, "fit_flag": None},
                          "lvdt_secondary_mm": {"fit_pct": None, "nrmse": 4e4, "max_error": 1.0,
                                                "fit_flag": "the channel varies by 1e-05 (std) against an error of 0.4 RMS"}},
             "heldout_noise_units": {"motor_current_A": 1.1}, "heldout_error": 2.0, "indexes": {}}
    result = {"causes": [{"effect": "<script>alert(1)</script>", "parameters": {"x": 1.0}, "intervals": {"x": [0.9, 1.1]},
                          "interval_method": "profile <i>widened</i>",
                          "interval_parts": {"x": {"profile": [0.95, 1.05], "allowance": 0.05,
                                                   "model_form_shifts": {"screw.v_slide x1/2 .. x2": 0.05}}},
                          "evidence": {"physics": "a & b", "delta_bic": 50.0, "null_threshold": 1.0, "cv_gain": 0.5,
                                       "signature": {"share_in_expected": 0.9, "expected_windows": ["steady"], "enrichment": 2.0},
                                       "ambiguous_with": [], "kind": "physical effect"}}],
              "headline": "Cause: <b>x</b>", "dropped": [{"effect": "gear_backlash", "step": 1, "why": "dropped at the final re-test"}],
              "unexplained": {"noise_units": 3.0, "limit": 1.5, "windows": ["load_reversal"], "channel": "motor_current_A",
                              "peak_time_s": [1.0, 1.1]},
              "calibration": [{"key": "gearbox.eta", "file_value": 0.625, "value": 0.7, "interval": [0.69, 0.71], "allowance": 0.004, "unit": "-",
                               "bounds": [0.5, 0.85], "reason": "efficiency", "at_bound": False},
                              # as the pipeline builds the row of an entry a named effect takes over
                              {**calibration_row(CalEntry("motor.f_v", "parameters", 0.0, 5e-4, "N*m*s/rad", "viscous",
                                                          3e-4)), "note": TAKEN_OVER},
                              {"key": "sensor.current_drift", "file_value": 0.0, "value": [0.01, -0.02], "interval": None,
                               "unit": "A", "bounds": [-0.3, 0.3], "reason": "drift", "at_bound": False},
                              {"key": "control.omega_c", "file_value": 115.0, "value": 170.0, "interval": [160.0, 170.0],
                               "unit": "rad/s", "bounds": [70.0, 170.0], "reason": "crossover", "at_bound": True},
                              {"key": "replay.delay_load", "file_value": 0.0, "value": 1e-6, "interval": [0.0, 2e-4],
                               "unit": "s", "bounds": [0.0, 0.008], "reason": "delay", "at_bound": True}],
              "candidates": [{"effect": "gear_backlash", "step": 1, "with": [], "delta_bic": 10.0, "null_threshold": 2.0,
                              "cv_gain": 0.1, "parameters": {"backlash_deg": 1.0}, "accepted": False, "suspect": True,
                              "gain_by_window": {"steady": 5.0, "speed_reversal": 1.0}, "expected_windows": ["speed_reversal"],
                              "failed": ["SUSPECT: signature"]}],
              "gain": {"baseline": entry, "calibrated": entry, "extended": {**entry, "heldout_reduction_pct": 50.0},
                       "measured": {"indexes": {}}}}
    result["calibration_at_bounds"] = strained(result["calibration"])
    result["replay"] = {"load_bandwidth_hz": 10.0, "load_filter": "Butterworth order 4, zero phase"}
    keys = ("I_mo_A", "I_ma_A", "E_vmax_pct", "E_vmean_pct", "t_bf_l_s", "t_bf_u_s", "t_fb_l_s", "t_fb_u_s")
    for e in (entry, result["gain"]["extended"], result["gain"]["measured"]):
        e["indexes"] = {k: None for k in keys}
    html = render_diagnosis(result, {"t": t, "measured": ch, "baseline": ch, "extended": ch}, disc,
                            {"data": "rig.csv", "base": "baseline", "duration_s": 2.0, "rate_hz": 1000.0, "seed": 0,
                             "wall_s": 1.0, "jobs": 1, "when": "today"})
    assert "<script>alert" not in html and "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert "a &amp; b" in html and "Cause: &lt;b&gt;x&lt;/b&gt;" in html
    assert html.count("<svg") == 4 and "src=" not in html and "<link" not in html
    assert "not meaningful" in html and "-4" not in html.split("lvdt_secondary_mm: fit %")[1].split("</tr>")[0]
    assert "AR(1): 0.1" in html and "AR )" not in html           # the noise model line names its order
    assert "Unexplained discrepancy: 3 noise units" in html and "load_reversal" in html
    assert "verify run --config" in html and "verify diff" in html
    assert "0.625" in html and "[0.69, 0.71]" in html                # calibrated beside the file value
    assert "model-form allowance" in html and "not as where the rig's value lies" in html   # what those intervals are
    assert "[0.69, 0.71] <span class=\"muted\">(model form +-0.004)" in html    # and how much of it is allowance
    assert "taken over by a named effect" in html                     # a calibration entry a named effect fits
    assert "profile &lt;i&gt;widened&lt;/i&gt;" in html               # the interval method, escaped
    assert "profile [0.95, 1.05], model form +-0.05" in html          # and each interval's parts
    assert "suspect" in html and "<b>speed_reversal 1</b>" in html   # gain per window, own windows marked
    edge = html.split("Calibration at the edge of its declared range:")[1].split("</p>")[0]
    assert "control.omega_c</span> 170 rad/s (range 70 to 170)" in edge and "delay_load" not in edge
    # how the load was replayed: low-passed (the default) or, with --load-bandwidth 0, as recorded
    assert "load is replayed low-passed at 10 Hz\n(Butterworth order 4, zero phase)" in html
    raw = render_diagnosis({**result, "replay": {"load_bandwidth_hz": None, "load_filter": "none"}},
                           {"t": t, "measured": ch, "baseline": ch, "extended": ch}, disc,
                           {"data": "rig.csv", "base": "baseline", "duration_s": 2.0, "rate_hz": 1000.0, "seed": 0,
                            "wall_s": 1.0, "jobs": 1, "when": "today"})
    assert "replayed as it is" in raw and "low-passed at" not in raw.split("<h2>Calibration</h2>")[1].split("<table>")[0]


def test_a_calibration_at_the_edge_of_its_range_is_said_in_the_headline_a_physical_zero_is_not():
    from thsa_verify.verification.diagnosis.pipeline import _verdict, strained

    def row(key, value, lo, hi, at):
        return {"key": key, "value": value, "bounds": [lo, hi], "unit": "-", "at_bound": at}

    table = [row("gearbox.eta", 0.5, 0.5, 0.85, True), row("replay.delay_load", 2e-5, 0.0, 0.008, True),
             row("motor.f_v", 0.0, 0.0, 5e-4, True), row("control.omega_c", 120.0, 70.0, 170.0, False),
             row("sensor.current_drift", [-0.1, -0.3], -0.3, 0.3, True), row("sensor.current_gain", None, 0.85, 1.15, False),
             {**row("load_path.d_ds", 8000.0, 8000.0, 200000.0, True), "interval": [8000.0, 150000.0]}]  # unconstrained
    assert [e["key"] for e in strained(table)] == ["gearbox.eta", "sensor.current_drift"]
    t = np.arange(0.0, 1.0, 0.001)
    held = {"heldout_error": 1.0}
    gain = {"baseline": {"heldout_error": 3.0}, "calibrated": held, "extended": held}
    v = _verdict(gain, [], None, None, t.size, {}, None, table)
    assert v["headline"].startswith("Calibration explains the discrepancy")
    assert "calibration at the edge of its declared range: gearbox.eta, sensor.current_drift" in v["headline"]
    assert [e["key"] for e in v["calibration_at_bounds"]] == ["gearbox.eta", "sensor.current_drift"]
    clean = _verdict(gain, [], None, None, t.size, {}, None, table[1:4])
    assert "edge" not in clean["headline"] and clean["calibration_at_bounds"] == []
    # the file's model at the noise level: the calibration was not needed, its bounds are not a finding
    quiet = {"baseline": held, "calibrated": held, "extended": held}
    v = _verdict(quiet, [], None, None, t.size, {}, None, table)
    assert v["headline"].startswith("No significant discrepancy") and "edge" not in v["headline"]


def test_model_form_constants_are_declared_with_a_factor_and_a_bad_factor_names_the_field(tmp_path):
    from thsa_verify.model.params import load_config
    from thsa_verify.verification.diagnosis.calibration import declared

    form = {f.key: f for f in declared(resolve("baseline")).model_form}
    assert set(form) == {"screw.v_slide", "noback.k_stick", "brake.k_stick"}
    assert form["screw.v_slide"].values() == pytest.approx((0.5, 2.0))            # 1 mm/s, factor 2 either way
    assert form["noback.k_stick"].values() == pytest.approx((1.0e5, 4.0e5))
    bad = tmp_path / "bad.yaml"
    bad.write_text("inherits: baseline\ncalibration:\n  model_form:\n"
                   "    screw.v_slide: {factor: 0.5, unit: mm/s, reason: x}\n")
    with pytest.raises(InputError, match=r"bad\.yaml.*model_form\.screw\.v_slide: factor 0\.5 must be above 1"):
        declared(load_config(bad))
    bad.write_text("inherits: baseline\ncalibration:\n  model_form:\n"
                   "    screw.v_slide: {factor: 2, unit: m/s, reason: x}\n")
    with pytest.raises(InputError, match=r"unit 'm/s' differs"):
        declared(load_config(bad))
    # the replay reads the input delays in seconds: a delay stated in another unit is an error naming the field
    bad.write_text("inherits: baseline\ncalibration:\n  replay:\n"
                   "    delay_load: {lo: 0, hi: 8, unit: ms, reason: x}\n")
    with pytest.raises(InputError, match=r"bad\.yaml.*calibration\.replay\.delay_load: unit 'ms': delays are stated in s"):
        declared(load_config(bad))


class _LinearProblem:
    """A stand-in for fitting.Problem: outputs linear in two parameters, no sensor terms."""

    def __init__(self, X: np.ndarray, y: np.ndarray):
        self.X, self.meas, self.sensor_bounds = X, y, {}

    def predict(self, assignment: dict) -> np.ndarray:
        th = np.array([assignment["e"]["a"], assignment["e"]["b"]])
        return (self.X @ th).reshape(self.meas.shape)


def test_simulated_fold_refits_equal_the_linear_prediction_on_a_linear_model_and_take_no_step_raising_the_training_ssr():
    from thsa_verify.verification.diagnosis.candidates import ParamSpec
    from thsa_verify.verification.diagnosis.fitting import simulated_folds
    from thsa_verify.verification.diagnosis.noise import NoiseModel

    rng = np.random.default_rng(4)
    n = 3000
    X = rng.normal(size=(2 * n, 2))
    y = (X @ np.array([1.0, -2.0]) + rng.normal(size=2 * n)).reshape(2, n)
    P = _LinearProblem(X, y)
    noise = NoiseModel(sigma={"trim_speed_mm_s": 1.0, "motor_current_A": 1.0})
    specs = [ParamSpec("e", "a", "-", -10.0, 10.0, None, ()), ParamSpec("e", "b", "-", -10.0, 10.0, None, ())]
    theta = np.linalg.lstsq(X, y.ravel(), rcond=None)[0]
    e = y.ravel() - X @ theta
    J = -X                                        # d residual / d parameter
    blocks = D.block_ids(n, 2, 0.001)
    r = simulated_folds(P, noise, specs, list(theta), J, blocks, D.N_FOLDS, D.CV_DAMPING)
    linear = D.linear_cv(e, J, blocks)
    assert [float(r[blocks == j] @ r[blocks == j]) for j in range(D.N_FOLDS)] == pytest.approx(linear, rel=1e-9)
    # with a Jacobian that points the wrong way (a linearisation far off), every fold's step raises the
    # training SSR (it climbs away from the training folds' optimum): none is taken, the held-out residual is
    # that of the full-record values
    r = simulated_folds(P, noise, specs, list(theta), X, blocks, D.N_FOLDS, D.CV_DAMPING)
    assert np.allclose(r, e)


class _ValleyProblem(_LinearProblem):
    """Outputs X1 a + X2 b^3 with X1 and X2 nearly collinear: along a, b's optimum moves along a curved valley."""

    def predict(self, assignment: dict) -> np.ndarray:
        a, b = assignment["e"]["a"], assignment["e"]["b"]
        return (self.X[:, 0] * a + self.X[:, 1] * b ** 3).reshape(self.meas.shape)


def test_profile_refits_the_other_parameters_along_a_curved_valley_where_one_linear_step_does_not():
    from scipy.optimize import minimize_scalar

    from thsa_verify.verification.diagnosis.candidates import ParamSpec, assignment_from
    from thsa_verify.verification.diagnosis.fitting import refit_others, residual
    from thsa_verify.verification.diagnosis.noise import NoiseModel

    rng = np.random.default_rng(5)
    n = 2000
    x1 = rng.normal(size=2 * n)
    X = np.column_stack([x1, x1 + 0.2 * rng.normal(size=2 * n)])
    y = (X @ np.array([1.0, 1.5 ** 3]) + rng.normal(size=2 * n)).reshape(2, n)
    P = _ValleyProblem(X, y)
    noise = NoiseModel(sigma={"trim_speed_mm_s": 1.0, "motor_current_A": 1.0})
    specs = [ParamSpec("e", "a", "-", -10.0, 10.0, None, ()), ParamSpec("e", "b", "-", 0.0, 5.0, None, ())]

    def ssr(a, b):
        e, _ = residual(P, noise, assignment_from(specs, [a, b]))
        return float(e @ e)

    b0 = minimize_scalar(lambda b: ssr(1.0, b), bounds=(0.0, 5.0), method="bounded", options={"xatol": 1e-10}).x
    J = np.column_stack([-X[:, 0], -3.0 * b0 ** 2 * X[:, 1]])       # d residual / d (a, b) at the optimum
    a = 2.5                                                          # far along the valley: b's optimum ~ 1.2
    exact = minimize_scalar(lambda b: ssr(a, b), bounds=(0.0, 5.0), method="bounded", options={"xatol": 1e-10}).fun
    one_step, _ = refit_others(P, noise, specs, [1.0, b0], J, 0, a, chords=1)
    chords, theta = refit_others(P, noise, specs, [1.0, b0], J, 0, a)
    assert theta[0] == a
    assert one_step - exact > 50.0                 # one linear step stays high on the valley's wall
    assert chords - exact < 0.02 * (one_step - exact)
    assert chords <= one_step <= ssr(a, b0)        # never a step that raises the SSR


def test_sensor_gain_interval_includes_what_the_efficiency_it_trades_with_leaves_open():
    """A current channel that reads eta_scale * x through a gain: only their product is fixed by the record
    on one sign of x. Conditional on the model the gain is known to ~0.1 %; its interval must include what the
    model parameter's own uncertainty moves it by, so it is far wider, and it must cover the truth."""
    from types import SimpleNamespace

    from thsa_verify.verification.diagnosis.candidates import ParamSpec, assignment_from
    from thsa_verify.verification.diagnosis.fitting import residual
    from thsa_verify.verification.diagnosis.noise import NoiseModel
    from thsa_verify.verification.diagnosis.sensor_intervals import sensor_sd

    n = 2000
    t = np.linspace(0.0, 10.0, n)
    x = 2.0 + np.sin(t)                                   # one sign: gain and scale trade off
    spd = np.cos(0.7 * t)
    rng = np.random.default_rng(4)

    class Problem:
        def __init__(self):
            self.n = n
            self.meas = np.vstack([spd + rng.normal(0, 0.05, n),
                                   1.05 * (0.8 * x) + rng.normal(0, 0.05, n)])   # true gain 1.05, scale 0.8
            self.drift_basis = [t, t ** 2]
            self.sensor_bounds = {"trim_speed_mm_s": [], "motor_current_A": [("gain", -0.15, 0.15)]}
            self.measured = SimpleNamespace(dt=t[1] - t[0])

        def predict(self, a):
            s = a.get("calibration", {}).get("scale", 1.0)
            # a weak second handle on the scale (a small term the gain cannot take) keeps it identifiable
            return np.vstack([spd, s * x + 0.02 * s ** 2 * np.sin(3 * t)])

    P = Problem()
    eng = SimpleNamespace(problem=P, predict_many=lambda assigns: [P.predict(a) for a in assigns])
    noise = NoiseModel(sigma={"trim_speed_mm_s": 0.05, "motor_current_A": 0.05})
    spec = ParamSpec("calibration", "scale", "-", 0.5, 1.2, None, ())
    best = min(np.linspace(0.7, 0.9, 401), key=lambda s: float(residual(P, noise, {"calibration": {"scale": s}})[0] @
                                                                residual(P, noise, {"calibration": {"scale": s}})[0]))
    e, beta = residual(P, noise, assignment_from([spec], [best]))
    h = 1e-6
    e2, _ = residual(P, noise, assignment_from([spec], [best + h]))
    state = SimpleNamespace(specs=[spec], theta=[best], J=((e2 - e) / h)[:, None],
                            assign=assignment_from([spec], [best]))
    seg = np.tile(np.arange(n) // 100, 2)
    naive_p, sand_p = D.block_sandwich(state.J, e, seg)
    sd = sensor_sd(eng, noise, state, e, beta, seg, naive_p, sand_p)["motor_current_A"]["gain"]
    gain = 1.0 + beta["motor_current_A"]["gain"]
    # conditional alone (the scale held at its fit) the gain's sd would be ~1e-3 of it
    naive, sand = D.block_sandwich(np.column_stack([x * best]) / 0.05, e[n:], seg[n:])
    conditional = float(np.sqrt(max(naive[0, 0], sand[0, 0])))
    assert sd > 5 * conditional
    assert gain - 1.96 * sd <= 1.05 <= gain + 1.96 * sd


def test_profile_crossings_of_a_coarsely_scanned_convex_profile_are_not_too_narrow():
    from thsa_verify.verification.diagnosis.pipeline import _crossing

    # a quadratic profile (x - 1)^2 scanned at points 2.5 apart, its lowest point between them: the
    # crossings of level 1 are 0 and 2; linear interpolation would put them at 0.29 and 1.33
    pts = [(-4.0, 25.0), (-1.5, 6.25), (0.5, 0.25), (3.0, 4.0)]      # the lowest point is pts[2]
    assert _crossing(pts, 2, 1, 1.0) == pytest.approx(2.0)
    assert _crossing(pts, 2, -1, 1.0) == pytest.approx(0.0)
    # further out: the bracket (-1.5, -4) and the point inward of it; level 9 -> x = -2
    assert _crossing(pts, 1, -1, 9.0) == pytest.approx(-2.0)
    # where the three points are concave the crossing is the linear one
    concave = [(-1.0, 5.0), (0.0, 0.0), (1.0, 0.8), (2.0, 1.2)]
    assert _crossing(concave, 2, 1, 1.0) == pytest.approx(1.5)


def test_the_ladder_skips_points_at_or_past_the_no_effect_value():
    from thsa_verify.verification.diagnosis.pipeline import _past_neutral

    by_id = {c.id: c for c in candidates(resolve("baseline"))}
    mu_s = by_id["noback_stribeck"].params[0]            # no effect at mu_s = mu_c = 4.5e-3 m
    assert mu_s.name == "mu_s_m" and mu_s.neutral == pytest.approx(4.5e-3)
    assert _past_neutral(mu_s, 9.0e-3, 4.5e-3)           # x0.5 of 2 mu_c: the model without the effect
    assert _past_neutral(mu_s, 8.5e-3, 4.25e-3)          # beyond it: static friction below the kinetic
    assert not _past_neutral(mu_s, 9.0e-3, 6.3e-3)       # x0.7: still a Stribeck rise
    assert not _past_neutral(mu_s, 9.0e-3, 18.0e-3)
    b = by_id["load_path_backlash"].params[0]            # no effect at 0: halving never reaches it
    assert b.neutral == 0.0 and not _past_neutral(b, 0.6, 0.3)


def test_step_error_factor_turns_the_shift_between_two_steps_into_the_whole_step_error():
    """Richardson: with an estimate c0 + c h^p, factor(h, h_fine) * (shift h -> h_fine) is the shift h -> 0."""
    from thsa_verify.verification.diagnosis.pipeline import step_error_factor

    for p in (1, 2):
        c0, c = 0.25, 3.0e2
        est = lambda h: c0 + c * h ** p     # noqa: E731
        shift = est(5e-5) - est(2e-5)
        assert step_error_factor(5e-5, 2e-5, p) * shift == pytest.approx(est(5e-5) - c0, rel=1e-12)
    assert step_error_factor(5e-5, 2e-5) == pytest.approx(5.0 / 3.0)   # the kernel's first order: the cautious one
    assert step_error_factor(5e-5, 2e-5, 2) < step_error_factor(5e-5, 2e-5, 1)
