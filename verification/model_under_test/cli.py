"""Command-line pieces of the model under test: ``--model`` / ``--model-map`` and ``export --fmu``."""
from __future__ import annotations

from pathlib import Path


def add_model_options(p) -> None:
    p.add_argument("--model", type=Path, default=None, metavar="FILE.fmu|MAP.yaml",
                   help="the model under test: an FMI 2.0 co-simulation FMU (driven by the model map it carries, "
                        "or by --model-map), or a model map naming its FMU (default: the built-in compiled model)")
    p.add_argument("--model-map", type=Path, default=None, metavar="MAP.yaml",
                   help="how to drive the --model FMU: its variables for our channels (units, signs), parameters, "
                        "faults and communication step (format: thsa_verify/verification/model_under_test/mapping.py)")


def activate_from(args):
    """Make the command's --model the model under test of this process and its workers (checked now,
    before any case runs: a bad FMU or map is one clear error)."""
    from thsa_verify.verification.model_under_test.model import activate

    return activate(getattr(args, "model", None), getattr(args, "model_map", None))


def add_export_options(p) -> None:
    p.add_argument("--fmu", type=Path, default=None, metavar="FILE.fmu",
                   help="package the THSA model as an FMI 2.0 co-simulation FMU (pythonfmu); its model map goes beside it")
    p.add_argument("--fmu-config", default="full", metavar="NAME|FILE",
                   help="configuration whose parameters the FMU carries (default: full)")
    p.add_argument("--fmu-step", type=float, default=None, metavar="S",
                   help="communication step the FMU's map asks for (default 1e-3 s, the log period)")


def export_fmu_command(args) -> None:
    from thsa_verify.verification.errors import InputError
    from thsa_verify.verification.model_under_test.export import DEFAULT_STEP_S, export_fmu

    step = DEFAULT_STEP_S if args.fmu_step is None else args.fmu_step
    if not step > 0:
        raise InputError("must be positive", field="--fmu-step")
    out = export_fmu(args.fmu, args.fmu_config, step)
    print(f"wrote {out['fmu']} (FMI 2.0 co-simulation, configuration '{out['config']}', {out['parameters']} parameters) "
          f"and its model map {out['map']}")
