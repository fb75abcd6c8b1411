"""Falsification benchmark of the STL requirements, in the ARCH-COMP protocol.

For each planted mutant (a model override that breaks, or nearly breaks, one mission requirement)
and the STL criteria of that requirement: ``--trials`` independent trials (default 10) with a fixed
budget of simulations each; a trial falsifies when one simulated scenario has negative robustness.
Reported per mutant and sampler: the falsification rate, the mean and median number of simulations
to the first falsification (over the falsified trials), and the median worst robustness. Samplers
(``verify explore``'s, one seed per trial, the same seeds for every sampler):

* ``guided``: the robustness-guided search of verification/exploration/guided.py (the uniform
  sampler's first third of the budget, then mutation of the lowest-margin scenario of each
  criterion, one step in three still a uniform draw);
* ``uniform``: independent uniform draws from the same domain (the ARCH-COMP random baseline);
* ``hypothesis`` (``--samplers guided,uniform,hypothesis``): Hypothesis generation with the
  robustness fed to ``hypothesis.target()`` (its target phase starts after half the budget).

Simulations are counted honestly: every scenario simulated up to and including the first
falsifying one, invalid ones included; a trial whose first falsification comes after the budget
(Hypothesis' budget counts valid examples only) does not count as falsified. A ``nominal`` row
per requirement (no mutation) is the false-alarm check.

Scenario domains: a requirement's own ``exploration:`` block where it has one (SAF-003, PER-001);
SAF-001 and SAF-002 have none, so the benchmark declares fault domains for them below. A row judges
the STL criteria not restricted to named cases; a row whose requirement is written ``ID/scope``
judges the STL criteria restricted to named cases instead, on the domain narrowed to those cases'
envelope (``verify explore``'s ``case_scope``: SAF-001's 0.45 s bound on SAF-011's 15 mm/s cases).

    nice -n 10 python tools/bench_falsify.py            # 10 trials x budget 30, guided vs uniform, one process
    nice -n 10 python tools/bench_falsify.py --draw-rate 100   # and each mutant's subtlety (uniform's per-draw rate)
    python tools/bench_falsify.py --trials 3 --budget 20 --mutants late-brake,early-monitor
    python tools/bench_falsify.py --json
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

from thsa_verify.verification.exploration.domain import domain_of, parse_domain
from thsa_verify.verification.exploration.explore import PROFILES, Task, explore_task
from thsa_verify.verification.requirements.items import load_requirements

# Domains for the requirements that declare none: faults during a steady trim, as THSA-SAF-011's.
BENCH_DOMAINS = {
    "THSA-SAF-001": {"strategy": "fault", "duration_s": 5, "load_N": [-20000, 20000], "speed_mm_s": [10, 15],
                     "faults": ["external_jam"], "fault_time_s": [1.5, 3.5]},
    "THSA-SAF-002": {"strategy": "fault", "duration_s": 5, "load_N": [-29000, 29000], "min_abs_load_N": 5000,
                     "speed_mm_s": [5, 15], "faults": ["load_path_failure"], "fault_time_s": [1.5, 3.5],
                     "fault_magnitudes": {"load_path_failure": {"backlash_mm": [5, 10]}}},
}

# (name, requirement, model overrides, what the mutation breaks); overrides None: the mutant of that id in
# verify mutate's catalogue (verification/mutation/catalogue.yaml), resolved against the domain's configuration.
MUTANTS = [
    ("nominal", "THSA-SAF-001", (), "shipped model (false-alarm check)"),
    ("jam-thresholds-x3", "THSA-SAF-001", ("monitor.jam_speed_threshold=30", "monitor.jam_angle_threshold=6"),
     "jam monitor speed and angle thresholds x3: detection slower, late at low speed or light load"),
    # SAF-001's time bound (0.45 s, on SAF-011's 15 mm/s cases): a late brake adds no screw travel (the screw has
    # stopped turning when the limiter slipped), so it breaks the time bound and not the travel bound.
    ("nominal", "THSA-SAF-001/scope", (), "shipped model (false-alarm check)"),
    ("late-brake", "THSA-SAF-001/scope", ("brake.t_engage_backup=0.5",), "backup POB engages 0.5 s after the command"),
    ("late-brake-subtle", "THSA-SAF-001/scope", ("brake.t_engage_backup=0.3",),
     "backup POB engages 0.3 s late: fail-frozen too late only where detection is slow"),
    ("jam-speed-threshold-x3", "THSA-SAF-001/scope", None, "catalogue: jam monitor speed threshold 3 x nominal"),
    ("jam-thresholds-x3", "THSA-SAF-001/scope", ("monitor.jam_speed_threshold=30", "monitor.jam_angle_threshold=6"),
     "jam monitor speed and angle thresholds x3: detection slower, late at low speed or light load"),
    ("nominal", "THSA-SAF-002", (), "shipped model (false-alarm check)"),
    ("early-monitor", "THSA-SAF-002", ("monitor.lvdt_threshold=0.5",),
     "LVDT threshold below the nominal deflection: the load path monitor fires before any failure"),
    ("early-monitor-subtle", "THSA-SAF-002", ("monitor.lvdt_threshold=1.3",),
     "LVDT threshold just above the light-load deflection: fires early only under heavy load"),
    ("lvdt-persistence-x10", "THSA-SAF-002", None, "catalogue: load path monitor persistence 10 x nominal"),
    ("nominal", "THSA-SAF-003", (), "shipped model (false-alarm check)"),
    ("weak-noback", "THSA-SAF-003", ("noback.mu_s=0.0005", "noback.mu_c=0.0004"),
     "no-back stick friction far below the screw-lead torque: back-driven at any load"),
    ("weak-noback-subtle", "THSA-SAF-003", ("noback.mu_s=0.0021", "noback.mu_c=0.00168"),
     "no-back friction just above the limit: drifts only with a low tolerance draw under heavy load"),
    # Subtle by uniform's rate (--draw-rate): 6 of 300 uniform draws (2.0 %) on seeds 5000-5009, apart from the
    # trial seeds, against 36/300 for mu_s = 0.0022 and 0/300 for 0.0024; weak-noback-subtle above is 18/100.
    ("weak-noback-rare", "THSA-SAF-003", ("noback.mu_s=0.0023", "noback.mu_c=0.00184"),
     "no-back friction nearer the limit: drifts only at the bottom of the mu_s tolerance band, 2 % of uniform draws"),
    ("nominal", "THSA-PER-001", (), "shipped model (false-alarm check)"),
    ("speed-gain-third", "THSA-PER-001", None, "catalogue: speed-loop gain a third of the design"),
    ("slow-speed-loop-subtle", "THSA-PER-001", ("control.omega_c=22",),
     "speed-loop crossover 22 rad/s: tracking error near 40 % only in the aiding quadrants at speed"),
]


def resolved_sets(name: str, sets, config: str) -> tuple[str, ...]:
    """The overrides of a mutant; a catalogue mutant's scale/add changes become absolute --set values."""
    if sets is not None:
        return tuple(sets)
    from thsa_verify.model.params import resolve
    from thsa_verify.verification.mutation.catalogue import load_catalogue

    m = {m.id: m for m in load_catalogue()}[name]
    s, withs = m.overrides(resolve(config))
    if withs:
        raise SystemExit(f"catalogue mutant {name} needs configuration variants ({withs}); exploration tasks take --set only")
    return tuple(s)
SAMPLERS = ("guided", "uniform")
# The ci profile without shrinking: Hypothesis shrinks after its first falsification, which never changes the
# simulations to falsify; the benchmark skips it (40 shrinks per falsified trial would double its wall time).
BENCH_PROFILE = replace(PROFILES["ci"], name="bench", max_shrinks=0, shrink_simulations=0)
LABELS = {"guided": "robustness-guided", "uniform": "uniform random", "hypothesis": "Hypothesis target()"}


def stl_criteria(req) -> tuple:
    return tuple(c for c in req.criteria if getattr(c, "compiled", None) is not None and not c.cases)


def base_task(req, sets, budget, scoped: bool = False) -> Task:
    """The bench task of one requirement: its unrestricted STL criteria on its domain, or (``scoped``) its
    STL criteria restricted to named cases on the domain narrowed to those cases (explore.scoped_criteria)."""
    dom = domain_of(req)
    if dom is None:
        dom = parse_domain(BENCH_DOMAINS[req.id], req.id, f"tools/bench_falsify.py:BENCH_DOMAINS[{req.id}]")
    scope = ""
    if scoped:
        from thsa_verify.verification.evidence.cases import load_cases
        from thsa_verify.verification.exploration.explore import scoped_criteria

        groups = [(label, sdom, tuple(c for c in crit if getattr(c, "compiled", None) is not None))
                  for label, sdom, crit in scoped_criteria(req, dom, load_cases())]
        groups = [g for g in groups if g[2]]
        if len(groups) != 1:
            raise SystemExit(f"{req.id}/scope needs exactly one group of STL criteria restricted to named cases ({len(groups)})")
        scope, dom, crit = groups[0]
    else:
        crit = stl_criteria(req)
    if not crit:
        raise SystemExit(f"{req.id} has no STL criterion that applies to generated scenarios")
    return Task(req.id, req.title, dom, crit, BENCH_PROFILE, budget, 0, tuple(sets), None, "hypothesis", False, scope)


def _trial(item):
    key, sampler, trial, task = item
    return key, sampler, trial, explore_task(task)


SUBTLE_DRAW_RATE = 0.05  # a mutant is subtle when some but fewer than 5 % of uniform draws falsify it (--draw-rate)
DRAW_RATE_SEEDS = range(5000, 5010)  # the draw rate is measured apart from the trial seeds (2000 + trial)


def draw_rate(task: Task, n: int) -> float:
    """Fraction of ``n`` uniform draws of the task's domain that falsify it (n // 10 draws on each of
    DRAW_RATE_SEEDS): the per-simulation chance p of uniform random, which defines how subtle a mutant is.
    A uniform trial of budget B then finds it with probability 1 - (1 - p)^B."""
    from thsa_verify.model.params import resolve
    from thsa_verify.verification.exploration.explore import Explorer, check_tolerances
    from thsa_verify.verification.exploration.strategies import UniformDraw, scenario

    cfg = resolve(task.domain.config, sets=list(task.sets))
    bands = check_tolerances(task.domain, cfg)
    ex = Explorer(task, cfg)
    hits = runs = 0
    for seed in DRAW_RATE_SEEDS:
        for i in range(max(1, n // len(DRAW_RATE_SEEDS))):
            out = ex.run(scenario(UniformDraw(seed * 1_000_003 + i), task.domain, bands))
            runs += 1
            hits += bool(out and out[0])
    return hits / runs


def falsified_within(r: dict, budget: int) -> int | None:
    """Simulations to the first falsification, None if none within the budget."""
    n = r.get("simulations_to_falsify")
    return n if r["falsified"] and n is not None and n <= budget else None


def run(trials: int, budget: int, jobs: int, only=None, samplers=SAMPLERS, progress=None, rate_draws: int = 0) -> list[dict]:
    reqs = {r.id: r for r in load_requirements().requirements}
    mutants = [m for m in MUTANTS if not only or m[0] in only or f"{m[0]}@{m[1]}" in only]
    items = []
    resolved, rates = {}, {}
    for name, rid, sets, _why in mutants:
        base = base_task(reqs[rid.partition("/")[0]], (), budget, scoped=rid.endswith("/scope"))
        resolved[(name, rid)] = sets = resolved_sets(name, sets, base.domain.config)
        base = replace(base, sets=sets)
        if rate_draws:
            rates[(name, rid)] = draw_rate(base, rate_draws)
            if progress:
                progress(f"{name}@{rid}: uniform draw rate {rates[(name, rid)]:.3f}")
        for s in range(trials):
            for sampler in samplers:
                items.append(((name, rid), sampler, s, replace(base, seed=2000 + s, sampler=sampler)))
    results: dict[tuple, list] = {}

    def note(key, sampler, s, r):
        results.setdefault((key, sampler), []).append(r)
        if progress:
            n = falsified_within(r, budget)
            progress(f"{key[0]}@{key[1]} {sampler} trial {s}: " + (f"falsified in {n}" if n else "not falsified")
                     + f" ({r['simulations']} sims, {r['wall_s']:.0f} s)")

    if jobs <= 1:
        for item in items:
            note(*_trial(item))
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            for out in pool.map(_trial, items):
                note(*out)
    rows = []
    for name, rid, sets, why in mutants:
        for sampler in samplers:
            rs = results[((name, rid), sampler)]
            hits = [r for r in rs if falsified_within(r, budget)]
            sims = [falsified_within(r, budget) for r in hits]
            worst = [r["worst_margin"] for r in rs if r["worst_margin"] is not None]
            rows.append({
                "mutant": name, "requirement": rid, "sets": list(resolved[(name, rid)]), "why": why, "sampler": sampler,
                "trials": len(rs), "falsified": len(hits), "rate": len(hits) / len(rs),
                "mean_sims_to_falsify": round(statistics.mean(sims), 2) if sims else None,
                "median_sims_to_falsify": statistics.median(sims) if sims else None,
                "median_worst_robustness": statistics.median(worst) if worst else None,
                "example_reason": hits[0]["reasons"][0] if hits and hits[0]["reasons"] else "",
                "median_wall_s": statistics.median([r["wall_s"] for r in rs]),
                "uniform_draw_rate": rates.get((name, rid)),
                "subtle": None if (name, rid) not in rates else 0 < rates[(name, rid)] < SUBTLE_DRAW_RATE,
            })
    return rows


def table(rows, trials, budget, wall, samplers=SAMPLERS) -> str:
    head = "".join(f" {LABELS[s]}: rate | mean / median sims |" for s in samplers)
    rated = any(r.get("uniform_draw_rate") is not None for r in rows)
    out = [f"STL falsification, ARCH-COMP protocol: {trials} trials x budget {budget} simulations per mutant and sampler "
           f"({wall:.0f} s)", ""]
    if rated:
        out[-1:] = ["", f"p: fraction of uniform draws that falsify (seeds {DRAW_RATE_SEEDS.start}-{DRAW_RATE_SEEDS.stop - 1}); "
                        f"subtle: 0 < p < {SUBTLE_DRAW_RATE:g}, so that a uniform trial of {budget} finds it with probability "
                        f"1 - (1 - p)^{budget} (given in brackets)", ""]
    out += ["| mutant | requirement |" + (" p (uniform per draw) |" if rated else "") + head,
            "|---|---|" + ("---|" if rated else "") + "---|---|" * len(samplers)]
    by = {(r["mutant"], r["requirement"], r["sampler"]): r for r in rows}
    seen = []
    for r in rows:
        k = (r["mutant"], r["requirement"])
        if k in seen:
            continue
        seen.append(k)
        cells = []
        for sampler in samplers:
            x = by[k + (sampler,)]
            sims = "-" if x["mean_sims_to_falsify"] is None else f"{x['mean_sims_to_falsify']:g} / {x['median_sims_to_falsify']:g}"
            cells += [f"{x['falsified']}/{x['trials']}", sims]
        if rated:
            p = r.get("uniform_draw_rate")
            cells.insert(0, "-" if p is None else f"{p:.3f}{' subtle' if r.get('subtle') else ''} "
                                                   f"[{1 - (1 - p) ** budget:.2f}]")
        out.append(f"| {k[0]} | {k[1]} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--budget", type=int, default=30, help="simulations per trial (both samplers)")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (default 1: the machine is shared)")
    ap.add_argument("--samplers", default=",".join(SAMPLERS), metavar="NAME,...",
                    help=f"samplers side by side (of {', '.join(LABELS)}; default {','.join(SAMPLERS)})")
    ap.add_argument("--progress", action="store_true", help="one line per trial on stderr")
    ap.add_argument("--mutants", default=None, metavar="NAME,...", help="only these mutants (NAME or NAME@REQUIREMENT)")
    ap.add_argument("--draw-rate", type=int, default=0, metavar="N",
                    help="also measure each mutant's subtlety: the fraction of N uniform draws (other seeds) that falsify it")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    only = set(args.mutants.split(",")) if args.mutants else None
    if only:
        known = {m[0] for m in MUTANTS} | {f"{m[0]}@{m[1]}" for m in MUTANTS}
        if only - known:
            ap.error(f"unknown mutant(s): {', '.join(sorted(only - known))}; mutants: {', '.join(sorted(known))}")
    samplers = tuple(args.samplers.split(","))
    if set(samplers) - set(LABELS):
        ap.error(f"unknown sampler(s): {', '.join(sorted(set(samplers) - set(LABELS)))}; samplers: {', '.join(LABELS)}")
    t0 = time.perf_counter()
    progress = (lambda m: print(m, file=sys.stderr, flush=True)) if args.progress else None
    rows = run(args.trials, args.budget, args.jobs, only, samplers, progress, args.draw_rate)
    wall = time.perf_counter() - t0
    if args.json:
        print(json.dumps({"trials": args.trials, "budget": args.budget, "samplers": list(samplers), "wall_s": round(wall, 1),
                          "rows": rows}, indent=2))
    else:
        print(table(rows, args.trials, args.budget, wall, samplers))
        for r in rows:
            if r["example_reason"] and r["sampler"] == samplers[0]:
                print(f"\n{r['mutant']} / {r['requirement']}: {r['example_reason'][:400]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
