"""Command line: ``wingaero analyze CASE.toml [--json] [--plot OUT] [--animate OUT]``, ``wingaero sweep``, ``wingaero tailor``, ``wingaero envelope``, ``wingaero claims``, ``wingaero reproduce``.

Exit status 0 on success, 2 on a bad case file or bad arguments (one line on stderr), 130 when
interrupted (Ctrl-C: one line saying which files were left as they were).
"""
import argparse
import json
import os
from pathlib import Path
import sys
import warnings


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2, as for a bad case file
        self.exit(2, f"wingaero: {message}\n")


def _wing_summary(res):
    err = res["discretization_error"]
    d = res["discretization"]
    lines = ["natural frequencies [Hz]: " + ", ".join(f"{f:.6g} ({name})" for f, name in
                                                      zip(res["natural_frequencies_hz"], res["mode_labels"]))]
    air = (f"air: {res['density_kg_m3']:.6g} kg/m^3"
           + ("" if res["altitude_m"] is None else f" (standard atmosphere at {res['altitude_m']:g} m)")
           + f", speed of sound {res['speed_of_sound_m_s']:.6g} m/s"
           + (", Prandtl-Glauert lift-curve slope at each point's Mach number"
              if res["compressibility"] == "prandtl-glauert" else ""))
    lines.append(air)

    def mach(kind):
        return f", Mach {res[kind + '_mach']:.3g}, EAS {res[kind + '_equivalent_airspeed_m_s']:.6g} m/s"
    v = res["divergence_speed_m_s"]
    lines.append("divergence: " + (f"{v:.6g} m/s (q_n = {res['divergence_dynamic_pressure_pa']:.6g} Pa){mach('divergence')}"
                                   if v is not None else f"none below {res['divergence_search_limit_m_s']:g} m/s"))
    if res["flutter_speed_m_s"] is None:
        lines.append(f"flutter: none below {res['flutter_search_limit_m_s']:g} m/s")
    else:
        lines.append(f"flutter: {res['flutter_speed_m_s']:.6g} m/s, {res['flutter_frequency_hz']:.6g} Hz, "
                     f"k = {res['flutter_reduced_frequency']:.5g}, branch {res['flutter_mode']} "
                     f"({res['flutter_mode_label']}){mach('flutter')}")
    flat = [x for e in err.values() for x in (e if isinstance(e, list) else [e])]
    worst = "not estimable" if None in flat else f"{max(flat):.1e}"
    lines.append(f"discretization: {d['terms']} terms per field on {len(d['element_breaks']) - 1} element(s), "
                 f"{d['unknowns']} unknowns; largest estimated relative error {worst}"
                 + ("" if d["converged"] else f" (tolerance {d['tolerance']:.0e} NOT reached)"))
    return lines


def _summary(res):
    lines = [res["title"], *_wing_summary(res)]
    for name, conf in res.get("configurations", {}).items():
        lines += [f"configuration {name!r}:", *("  " + line for line in _wing_summary(conf))]
    return "\n".join(lines)


def _plot(case, res, path):
    import matplotlib
    matplotlib.use("Agg")
    from .analysis import figure_datasets
    from .plotting import case_figure
    vg, shapes = figure_datasets(case, res.wing)
    if vg is None:
        print("wingaero: --plot: no V-g diagram in vacuum (flow.density = 0)", file=sys.stderr)
        return
    case_figure(vg, shapes, res.wing).savefig(path, dpi=120)
    print(f"picture written to {path}", file=sys.stderr)


def _animate(case, res, path):
    import matplotlib
    matplotlib.use("Agg")
    from .analysis import flutter_shape_dataset
    from .plotting import flutter_animation
    shape = flutter_shape_dataset(case, res.wing)
    if shape is None:
        print(f"wingaero: --animate: no flutter below {case.max_speed:g} m/s, nothing to animate",
              file=sys.stderr)
        return 1
    flutter_animation(shape, path)
    print(f"animation written to {path}", file=sys.stderr)
    return 0


def _stamp(path):
    """What tells a file apart from its next version (a rename gives a new inode), None when there is none."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_ino, st.st_mtime_ns, st.st_size


def _files(paths):
    folders = {p.parent for p in paths}
    return str(paths[0]) if len(paths) == 1 else (
        ", ".join(p.name for p in paths) + f" in {folders.pop()}" if len(folders) == 1 else ", ".join(map(str, paths)))


def _interrupted(before):
    """One line: which of the command's files (``before``: path -> its stamp when the command started) are
    as they were and which it wrote before the interrupt (each file is written whole or not at all)."""
    written = [p for p, stamp in before.items() if _stamp(p) != stamp]
    kept = [p for p, stamp in before.items() if p not in written and stamp is not None]
    said = ([f"{_files(written)} written"] if written else []) + (
        [f"{_files(kept)} left as {'it was' if len(kept) == 1 else 'they were'}"] if kept else [])
    return "; ".join(said) or "nothing written"


def main(argv=None):
    # The model's matrices are small (16-60 unknowns), where BLAS threads cost more than they give: the command
    # runs one BLAS thread per process, in the process itself (--jobs 1, analyze) as in its workers, unless the
    # environment says otherwise. numpy reads it once, when first imported: below, not when this module is.
    for variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(variable, "1")
    before = {}
    try:
        return _main(argv, before)
    except KeyboardInterrupt:
        print(f"wingaero: interrupted: {_interrupted(before)}", file=sys.stderr)
        return 130


def _main(argv, before):
    """The command of ``argv``; ``before`` receives the files it may write, with their stamps, before it runs."""
    import numpy as np
    from .analysis import analyze
    from .cases import EXAMPLES, CaseError, load_case, output_folder
    parser = _Parser(prog="wingaero", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("analyze", help="frequencies, divergence and flutter of a case file")
    p.add_argument("case", nargs="?", help="TOML case file, or the name of a packaged example (see --list)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--list", action="store_true", help="list the packaged example cases")
    p.add_argument("--plot", metavar="OUT", help="also draw V-g, V-f and the mode shapes to OUT (.png, .svg or .pdf)")
    p.add_argument("--animate", metavar="OUT", help="also draw the flutter mode over one cycle to OUT "
                                                     "(.gif; .mp4 when ffmpeg is installed)")
    p.set_defaults(outputs=lambda args: [args.plot, args.animate])
    c = sub.add_parser("claims", help="the paper's claims with their criteria, deciding numbers and verdicts")
    c.add_argument("--json", action="store_true", help="print a JSON array of claims")
    from .envelope import add_parser as add_envelope
    from .reproduce import add_parser as add_reproduce
    from .sweep import add_parser as add_sweep
    from .tailor import add_parser as add_tailor
    add_reproduce(sub)
    add_sweep(sub)
    add_tailor(sub)
    add_envelope(sub)
    args = parser.parse_args(argv)
    before.update({Path(f): _stamp(f) for f in getattr(args, "outputs", lambda args: [])(args) if f is not None})
    if args.command == "claims":
        from .claims import evaluate, load_datasets
        rows = evaluate(load_datasets())
        if args.json:
            print(json.dumps(rows))
        else:
            for r in rows:
                print(f"[{r['verdict']}] {'Fig. ' * r['figure'][0].isdigit()}{r['figure']}: {r['claim']}\n    criterion: {r['criterion']}\n"
                      f"    number: {r['number']}")
                if r["ply_angles_all"] != r["ply_angles"]:
                    print(f"    over every computed ply angle ({r['ply_angles_all']}): {r['number_all']}")
        return 0
    if args.command == "analyze" and args.list:
        for name in EXAMPLES:
            print(f"{name}: {load_case(name).title}")
        return 0
    if args.command == "analyze" and args.case is None:
        parser.error("analyze: a case file or example name is required (or --list)")
    if args.command == "analyze" and args.plot and not args.plot.lower().endswith((".png", ".svg", ".pdf")):
        parser.error(f"analyze --plot {args.plot}: the picture is a .png, .svg or .pdf file")
    if args.command == "analyze" and args.animate and not args.animate.lower().endswith((".gif", ".mp4")):
        parser.error(f"analyze --animate {args.animate}: the animation is a .gif or .mp4 file")
    if args.command == "analyze" and args.animate and args.animate.lower().endswith(".mp4"):
        import matplotlib.animation
        if not matplotlib.animation.FFMpegWriter.isAvailable():
            parser.error(f"analyze --animate {args.animate}: an .mp4 needs ffmpeg, which is not installed (write a .gif)")
    for option in ("plot", "animate"):
        if args.command == "analyze" and getattr(args, option):
            try:
                output_folder(f"--{option}", getattr(args, option))
            except CaseError as err:
                parser.error(str(err))
    if args.command == "analyze":
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                case = load_case(args.case)
                res = analyze(case)
            for message in [*dict.fromkeys(str(w.message).splitlines()[0] for w in caught), *res.mach_warnings()]:
                print(f"wingaero: warning: {message}", file=sys.stderr)
        except (np.linalg.LinAlgError, FloatingPointError) as err:
            # values each in range but together beyond double precision (e.g. 1e-9 m chord, 1e16 N m^2)
            print(f"wingaero: {args.case}: the case cannot be solved in double precision ({err})", file=sys.stderr)
            return 2
        except ValueError as err:  # CaseError, or a solver's refusal that names the key (solution.terms, ...)
            print(f"wingaero: {err}", file=sys.stderr)
            return 2
        print(json.dumps(res.to_json(), allow_nan=False) if args.json else _summary(res.to_json()))
        if args.plot:
            _plot(case, res, args.plot)
        if args.animate:
            return _animate(case, res, args.animate)
        return 0
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
