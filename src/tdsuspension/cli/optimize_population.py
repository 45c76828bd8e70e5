"""``tdsuspension optimize --population``: the robust design over a study's population, and
the pieces every search of ``optimize`` shares (the progress bar, the ``--tune`` and
``--bounds`` design space)."""

from __future__ import annotations

import sys

from ..errors import ParameterError
from ._common import emit


class _Progress:
    """A one-line progress bar on stderr (drawn only when stderr is a terminal)."""

    def __init__(self, total: int, *, enabled: bool, width: int = 30) -> None:
        self.total, self.enabled, self.width = total, enabled, width

    def __call__(self, iteration: int, best: float) -> None:
        if not self.enabled:
            return
        done = iteration + 1
        filled = int(round(self.width * done / self.total))
        best_text = f"{best:.6g}" if best != float("inf") else "none feasible yet"
        sys.stderr.write(f"\roptimize [{'#' * filled}{'.' * (self.width - filled)}] "
                         f"{done}/{self.total}  best J = {best_text}   ")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _design_space(plant, tune, args):
    """The design space of ``--tune`` and ``--bounds`` on `plant`; a refusal shows the
    option's text as typed (``--tune = 'g_front,g_middle'``, ``--bounds 'g_x=1:2'``)."""
    from ..optimize.space import DesignSpace

    bounds, texts = _parse_bounds(args.bounds)
    try:
        return DesignSpace.from_names(plant, tune, bounds=bounds, g_bounds=args.g_bounds,
                                      tau_bounds=args.tau_bounds, option="--tune", bounds_option="--bounds")
    except ParameterError as exc:
        if exc.parameter == "--tune" and args.tune is not None:
            subject = f"--tune = {args.tune!r}"
        elif exc.parameter == "--bounds" and isinstance(exc.value, dict):
            subject = f"--bounds {texts[next(iter(exc.value))]!r}"
        else:
            raise
        raise exc.restated(subject, parameter=exc.parameter, value=exc.value) from None


def _parse_bounds(items) -> tuple[dict, dict]:
    """``({VAR: (LO, HI)}, {VAR: the entry as typed})`` of the ``--bounds`` entries."""
    out, typed = {}, {}
    for text in items:
        name, eq, rest = (part.strip() for part in text.partition("="))
        lo_text, colon, hi_text = rest.partition(":")
        try:
            lo, hi = float(lo_text), float(hi_text)
        except ValueError:
            lo = hi = float("nan")
        if not eq or not colon or not name or lo != lo or hi != hi:
            raise ParameterError(f"--bounds {text!r} is not allowed: the form is VAR=LO:HI with numbers "
                                 "(e.g. g_front=-20000:20000)", parameter="bounds", value=text)
        if name in out:
            raise ParameterError(f"--bounds {text!r} is not allowed: {name} is given twice",
                                 parameter="bounds", value=text)
        out[name] = (lo, hi)
        typed[name] = text
    return out, typed


def _population_conflicts(args) -> None:
    from ._model import is_default_model

    given = [name for name, value in (("--model", None if is_default_model(args.model) else args.model),
                                      ("--road", args.road), ("--road-seed", args.road_seed),
                                      ("--evaluator", args.evaluator), ("--z-max", args.z_max),
                                      ("--road-class", args.road_class), ("--speed", args.speed),
                                      ("--force-limit", args.force_limit), ("--params", args.params),
                                      ("--set", args.assignments or None),
                                      ("--channel", args.channels or None))
             if value is not None]
    if given:
        raise ParameterError(f"{given[0]} is not allowed with --population: the study file names the model, its "
                             "values, the roads and the spectral evaluator")


def _summary_line(label: str, s: dict) -> str:
    def num(x):
        return "unstable" if x is None else f"{x:.6g}"

    if "design" in s or "violated" in s:
        state = (f"{s['unstable']} of {len(s['members'])} members UNSTABLE or outside a constraint"
                 if s["unstable"] else f"all {len(s['members'])} members stable and within the constraints")
    if "design" in s:
        design = ", ".join(f"{k} = {v:.10g}" for k, v in s["design"].items())
    else:
        if "violated" not in s:
            state = (f"{s['unstable']} of {len(s['members'])} members UNSTABLE" if s["unstable"]
                     else f"all {len(s['members'])} members stable")
        design = f"g = {s['g']:.10g} N/m, tau = {s['tau']:.10g} s"
    if s.get("violation_probability") is not None:
        largest = s["largest_probability"]
        state += (f"; largest probability of exceeding a travel or lift-off limit in {s['window_s']:g} s: "
                  f"{'-' if largest is None else format(largest, '.3g')} (allowed {s['violation_probability']:g})")
    return (f"{label}: {design}; J over the population: mean "
            f"{num(s['mean'])}, median {num(s['q50'])}, 90 % {num(s['q90'])}, worst {num(s['worst'])} ({state})")


#: Members listed one per line in the text output of --population (the JSON has them all).
_TABLE_MEMBERS = 24


def _population_table(table: list, reference: str) -> list[str]:
    """Member by member: factors, J at both designs, each output's ratio to passive at the reference."""
    if not table or len(table) > _TABLE_MEMBERS:
        return []

    def num(x, fmt="{:.4g}"):
        return "-" if x is None else fmt.format(x)

    outputs = list(table[0]["ratio_reference"])
    lines = [f"  per member (J; RMS / passive RMS at the {reference}: {', '.join(outputs)}):"]
    for row in table:
        factors = ", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in row["factors"].items())
        ratios = " ".join(num(row["ratio_reference"][k], "{:.3g}") for k in outputs)
        exceed = ""
        if "P_robust" in row:
            largest = [None if p is None else max(v for v in p.values() if v is not None)
                       if any(v is not None for v in p.values()) else None
                       for p in (row["P_robust"], row["P_reference"])]
            exceed = f"; largest P(exceed) robust {num(largest[0], '{:.3g}')}, {reference} {num(largest[1], '{:.3g}')}"
        lines.append(f"    {row['member']:>4} {factors or '(base)'}: J robust {num(row['J_robust'])}, "
                     f"{reference} {num(row['J_reference'])}; ratios {ratios}{exceed}")
    return lines


def _population_files(args, study) -> None:
    """No output may be the study file or a file it names (its model, its road profile),
    through any spelling or link (as ``optimize --model FILE --plot`` is checked); then
    that no output is a file tdsuspension did not write or a symbolic link."""
    from .._io import check_distinct, check_replaceable
    from ..studies.spec import INPUT_NAMES

    inputs = {"--population": args.population,
              **{f"--population's {INPUT_NAMES[key]}": str(path) for key, path in study.input_files().items()}}
    typed = getattr(args, "typed_outputs", {})
    outputs = {option: typed.get(dest, getattr(args, dest)) for dest, option in (("plot", "--plot"), ("csv", "--csv"))
               if getattr(args, dest, None) is not None}
    check_distinct(inputs=inputs, outputs=outputs)
    for option, typed_path in outputs.items():
        check_replaceable(option, typed_path)


def _population_budget(args, study) -> None:
    """The search's whole work, refused up front (before any member is built)."""
    from ..studies.robust import check_population_budget

    check_population_budget(study, particles=args.particles, iterations=args.iterations,
                            names=("--particles", "--iterations", "--population"))


def run_population(args) -> int:
    from .._json import to_jsonable
    from ..studies import read_study
    from ..studies.robust import RobustCriterion, check_violation_probability, optimize_population

    _population_conflicts(args)
    violation = 0.0 if args.max_violation is None else args.max_violation
    if not 0 <= violation < 1:
        raise ParameterError(f"--max-violation = {args.max_violation!r} is not allowed: must be a share of the "
                             "members, 0 <= P < 1")
    criterion = RobustCriterion.parse("worst" if args.robust is None else args.robust, option="--robust",
                                      max_violation=violation)
    probability = check_violation_probability(args.violation_probability, option="--violation-probability")
    study = read_study(args.population, option="--population")
    _population_files(args, study)
    _population_budget(args, study)
    if args.spectrum is not None:
        import dataclasses

        study = dataclasses.replace(study, spectrum=args.spectrum)
    show = not args.json and sys.stderr.isatty()
    progress = _Progress(args.iterations if args.iterations and args.iterations > 0 else 1, enabled=show)
    try:
        tune = None if args.tune is None else [part.strip() for part in args.tune.split(",")]
        if tune is not None and len(study.plant().channels) < 2:
            raise ParameterError(f"--tune is not allowed with --population for model {study.plant().name!r}: it "
                                 "has one delayed channel, whose box --g-bounds and --tau-bounds give")
        if tune is None and args.bounds:
            raise ParameterError(f"--bounds {args.bounds[0]} is not allowed with --population without --tune: "
                                 "--g-bounds and --tau-bounds give the box of the one channel's (g, tau)")
        if tune is None and len(study.plant().channels) > 1:
            # a model with several channels: every channel's g and tau, as optimize --model does
            from ..optimize.space import tunable_variables

            tune = list(tunable_variables(study.plant()))
        box = None
        if tune is not None:
            box, _ = _parse_bounds(args.bounds)
            _design_space(study.plant(), tune, args)     # refusals name the options as typed
        result = optimize_population(study, robust=criterion, method=args.method, particles=args.particles,
                                     iterations=args.iterations, seed=args.seed, g_bounds=args.g_bounds,
                                     tau_bounds=args.tau_bounds, polish=args.polish, callback=progress,
                                     tune=tune, bounds=box, violation_probability=probability)
    finally:
        progress.close()
    out = to_jsonable(result.to_dict())
    reference = {"paper": "paper's optimum", "nominal": "nominal optimum"}.get(result.reference, "study's design")
    lines = [f"study {study.name!r}: {out['members']} members (model {study.model}, road {study.road}), "
             f"spectral evaluator ({study.spectrum} spectrum); criterion: {criterion.name} of J; "
             f"method: {out['method']}, {out['particles']} "
             f"particles x {out['iterations']} iterations, seed {out['seed']}",
             _summary_line("robust optimum", out["robust"]),
             _summary_line(reference, out["paper"])]
    if out.get("note"):
        lines.append("note: " + out["note"])
    lines += _population_table(out["table"], reference)
    if args.plot:
        from ..plotting.studies import plot_population

        plot_population(out["table"], reference=reference, path=args.plot)
        out["plot"] = args.plot
        lines.append(f"figure written to {args.plot}")
    if result.invalid:
        lines.append(f"{len(result.invalid)} member(s) left out (values the model refuses), first: "
                     f"{result.invalid[0][1]}")
    if not result.feasible:
        lines.append("no design keeps every member stable" + (" and within the constraints" if tune or probability is not None else "")
                     + " (exit code 1): " + (result.search.message or ""))
    lines.append(f"{out['evaluations']} designs on the whole population in {result.seconds:.2f} s")
    emit(args, out, "\n".join(lines))
    return 0 if result.feasible else 1
