"""Command line: ``wingaero analyze CASE.toml [--json] [--plot OUT] [--animate OUT]``, ``wingaero sweep``, ``wingaero tailor``, ``wingaero envelope``, ``wingaero claims``, ``wingaero reproduce``, ``wingaero cite``.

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
    panels = res["panels"]
    if panels is not None:
        lines.append(f"doublet lattice: {panels['chordwise']} x {panels['spanwise']} panels; " + (
            "the panel mesh's estimated error is included" + ("" if panels["converged"] else
                                                             f" (tolerance {panels['tolerance']:.0e} NOT reached)")
            if panels["mesh_error_included"] else "fixed by flow.panels, its error NOT included"))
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


def _engine_arguments(p):
    """Where a command's points run (:func:`wingaero.engine.open_engine`)."""
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on a dask scheduler ('local': a LocalCluster)")


def _sweep(args):
    """``wingaero sweep``."""
    from .cases import CaseError, output_folder, parse_case, read_case_data
    from .datasets import write
    from .engine import open_engine
    from .sweep import grid_cases, parse_vary, sweep
    try:
        if args.output.suffix != ".nc":
            raise CaseError(f"-o {args.output}: the output is a netCDF file (.nc)")
        output_folder("-o", args.output)
        if not 1 <= args.frequencies <= 50:
            raise CaseError(f"--frequencies: must be in 1-50 (got {args.frequencies})")
        data = read_case_data(args.case)
        if parse_case(data).air.compressibility != "none" and args.sensitivities:
            raise CaseError("--sensitivities: the derivatives are those of the incompressible flutter point; "
                            "they need flow.compressibility = 'none'")
        varies = [parse_vary(v, data) for v in args.vary]
        if len({k for k, _ in varies}) != len(varies):
            raise CaseError("--vary: a key is given twice")
        if args.jobs is not None and args.jobs < 1:
            raise CaseError("--jobs: must be >= 1")
        grid_cases(data, varies)  # every point valid before anything is computed
    except CaseError as err:
        print(f"wingaero: {err}", file=sys.stderr)
        return 2
    with open_engine(args.jobs, args.dask) as engine:
        ds = sweep(data, varies, engine, args.frequencies, args.sensitivities)
    out = write(ds, args.output.stem, args.output.parent)
    print(f"{ds.flutter_speed.size} points written to {out}", file=sys.stderr)
    print(json.dumps({"output": str(out), "dimensions": dict(ds.flutter_speed.sizes)}))
    return 0


def _sweep_parser(sub):
    p = sub.add_parser("sweep", help="analyze a case over a grid of any of its numbers; write a CF netCDF dataset")
    p.add_argument("case", help="TOML case file, or the name of a packaged example")
    p.add_argument("--vary", action="append", required=True, metavar="KEY=SPEC",
                   help="a dotted key of the case file and its values: START:STOP:STEP (STOP included) or "
                        "V1,V2,... (repeat for more dimensions)")
    p.add_argument("-o", "--output", type=Path, required=True, help="the netCDF file to write (.nc)")
    p.add_argument("--frequencies", type=int, default=3, help="natural frequencies per point (default 3)")
    p.add_argument("--sensitivities", action="store_true",
                   help="add d(flutter speed)/d(key) and d(flutter frequency)/d(key) for every varied key")
    _engine_arguments(p)
    p.set_defaults(run=_sweep, outputs=lambda args: [args.output])


def _tailor(args):
    """``wingaero tailor``."""
    from .cases import CaseError, assign, output_folder, parse_case, read_case_data
    from .datasets import finalize, write
    from .engine import open_engine
    from .tailor import parse_design, tailor
    try:
        if args.output is not None and args.output.suffix != ".nc":
            raise CaseError(f"-o {args.output}: the output is a netCDF file (.nc)")
        if args.output is not None:
            output_folder("-o", args.output)
        data = read_case_data(args.case)
        if parse_case(data).air.compressibility != "none":
            raise CaseError("flow.compressibility: tailor searches with the incompressible flutter speeds' "
                            "gradients; use 'none' (analyze the tailored design with the correction)")
        designs = [parse_design(d, data) for d in args.design]
        if len({k for k, _, _ in designs}) != len(designs):
            raise CaseError("--design: a key is given twice")
        for key, lo, hi in designs:  # both ends must be valid cases
            for v in (lo, hi):
                try:
                    parse_case(assign(data, key, v))
                except CaseError as err:
                    raise CaseError(f"--design {key}: at {v:g}: {err}") from None
        if args.jobs is not None and args.jobs < 1:
            raise CaseError("--jobs: must be >= 1")
    except CaseError as err:
        print(f"wingaero: {err}", file=sys.stderr)
        return 2
    with open_engine(args.jobs, args.dask) as engine:
        result, ds = tailor(data, designs, engine)
    if args.output is not None:
        title = parse_case(data).title
        finalize(ds, f"Tailoring of {title!r}: " + ", ".join(k for k, _, _ in designs), {"case": data, "design": designs},
                 f"Robust margin (min over store configurations of min(V_F, V_D)) of {title!r} over a grid of "
                 + ", ".join(k for k, _, _ in designs) + ", with the refined robust design in the attributes.")
        print(f"map written to {write(ds, args.output.stem, args.output.parent)}", file=sys.stderr)
    public = {k: result[k] for k in ("design", "margin_m_s", "critical_configuration", "configurations")}
    if args.json:
        print(json.dumps(public))
    else:
        print("design: " + ", ".join(f"{k} = {v:.4g}" for k, v in result["design"].items()))
        print(f"robust margin: {result['margin_m_s']:.5g} m/s, critical configuration {result['critical_configuration']!r}")
        for name, r in result["configurations"].items():
            vf, vd = r["flutter_speed_m_s"], r["divergence_speed_m_s"]
            print(f"  {name}: flutter {'none' if vf is None else f'{vf:.5g} m/s, branch ' + str(r['flutter_mode'])}; "
                  f"divergence {'none' if vd is None else f'{vd:.5g} m/s'}")
    return 0


def _tailor_parser(sub):
    p = sub.add_parser("tailor", help="the design with the largest margin over every store configuration")
    p.add_argument("case", help="TOML case file (with [[configurations]]), or a packaged example's name")
    p.add_argument("--design", action="append", required=True, metavar="KEY=LO:HI",
                   help="a dotted key of the case file and its range (repeat for more design variables)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("-o", "--output", type=Path, help="write the evaluated designs (the map) to this netCDF file")
    _engine_arguments(p)
    p.set_defaults(run=_tailor, outputs=lambda args: [args.output])


def _envelope(args):
    """``wingaero envelope``."""
    import copy
    from .cases import CaseError, output_folder, parse_case, read_case_data
    from .datasets import write
    from .engine import open_engine
    from .envelope import envelope
    from .sweep import grid_cases, parse_values
    try:
        if args.output is not None and args.output.suffix != ".nc":
            raise CaseError(f"-o {args.output}: the output is a netCDF file (.nc)")
        if args.plot is not None and args.plot.suffix not in (".png", ".svg", ".pdf"):
            raise CaseError(f"--plot {args.plot}: the picture is a .png, .svg or .pdf file")
        if args.output is None and args.plot is None:
            raise CaseError("envelope: give -o OUT.nc, --plot OUT.png or both")
        for option, path in (("-o", args.output), ("--plot", args.plot)):
            if path is not None:
                output_folder(option, path)
        data = read_case_data(args.case)
        parse_case(data)
        altitudes = parse_values(args.altitude, "flow.altitude")
        probe = copy.deepcopy(data)
        probe.setdefault("flow", {}).pop("density", None)
        grid_cases(probe, [("flow.altitude", altitudes)])  # every altitude valid before anything is computed
        if args.jobs is not None and args.jobs < 1:
            raise CaseError("--jobs: must be >= 1")
    except CaseError as err:
        print(f"wingaero: {str(err).replace('--vary', '--altitude')}", file=sys.stderr)
        return 2
    with open_engine(args.jobs, args.dask) as engine:
        ds = envelope(data, altitudes, engine)
    if args.output is not None:
        print(f"{ds.flow_altitude.size} altitudes written to {write(ds, args.output.stem, args.output.parent)}",
              file=sys.stderr)
    if args.plot is not None:
        import matplotlib
        matplotlib.use("Agg")
        from .plotting import envelope_figure
        envelope_figure(ds).savefig(args.plot, dpi=120)
        print(f"picture written to {args.plot}", file=sys.stderr)
    print(json.dumps({"output": None if args.output is None else str(args.output),
                      "plot": None if args.plot is None else str(args.plot), "altitudes": int(ds.flow_altitude.size)}))
    return 0


def _envelope_parser(sub):
    p = sub.add_parser("envelope", help="flutter and divergence boundaries (TAS, EAS, Mach) against altitude")
    p.add_argument("case", help="TOML case file, or the name of a packaged example")
    p.add_argument("--altitude", required=True, metavar="START:STOP:STEP",
                   help="altitudes [m] of the 1976 standard atmosphere (STOP included), or V1,V2,...")
    p.add_argument("-o", "--output", type=Path, help="the netCDF file to write (.nc)")
    p.add_argument("--plot", type=Path, help="the picture to draw (.png, .svg or .pdf)")
    _engine_arguments(p)
    p.set_defaults(run=_envelope, outputs=lambda args: [args.output, args.plot])


def _reproduce_folder(args):
    """Where ``wingaero reproduce`` writes: coarse grids never replace the committed full-resolution files."""
    from .datasets import data_dir
    return data_dir() / "fast" if args.fast else data_dir()


def _reproduce(args):
    """``wingaero reproduce``."""
    import importlib.util
    from .engine import open_engine
    from .reproduce import generate
    from .studies import STUDIES
    names = args.only or list(STUDIES)
    unknown = [n for n in names if n not in STUDIES]
    if unknown:
        print(f"wingaero: --only: unknown dataset {unknown[0]!r} (allowed: {', '.join(STUDIES)})", file=sys.stderr)
        return 2
    if args.jobs is not None and args.jobs < 1:
        print("wingaero: --jobs: must be >= 1", file=sys.stderr)
        return 2
    directory = _reproduce_folder(args)
    if args.dask and importlib.util.find_spec("distributed") is None:
        print("wingaero: --dask: needs the dask extra (pip install 'wingaero[dask]')", file=sys.stderr)
        return 2
    with open_engine(args.jobs, args.dask) as engine:
        if args.dask:
            print(f"dask scheduler: {engine.client.scheduler.address}", file=sys.stderr)
        for name in names:
            generate(name, fast=args.fast, engine=engine, directory=directory)
    return 0


def _reproduce_parser(sub):
    p = sub.add_parser("reproduce", help="regenerate every dataset in data/ (or $WINGAERO_DATA)")
    p.add_argument("--fast", action="store_true",
                   help="coarse grids (a subset of the full ones), written to the data directory's fast/ folder")
    p.add_argument("--only", action="append", metavar="NAME", help="only this dataset (repeatable)")
    _engine_arguments(p)
    from .studies import STUDIES
    p.set_defaults(run=_reproduce, outputs=lambda args: [_reproduce_folder(args) / f"{n}.nc" for n in args.only or STUDIES])


def _cite(args):
    """``wingaero cite``."""
    from .cite import bibtex, cff, citation
    try:
        c = citation(args.name)
    except ValueError as err:
        print(f"wingaero: {err}", file=sys.stderr)
        return 2
    print((bibtex(c) if args.format == "bibtex" else cff(c)).rstrip("\n"))
    return 0


def _cite_parser(sub):
    from .cite import FORMATS
    p = sub.add_parser("cite", help="a citation of one committed dataset (title, version, commit, date, sha256, paper)")
    p.add_argument("name", help="a dataset of data/ (fig06_07_clean_flutter, ...)")
    p.add_argument("--format", choices=FORMATS, default="bibtex", help="bibtex (default) or cff")
    p.set_defaults(run=_cite)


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
    except BrokenPipeError:  # the reader went away (`wingaero cite NAME | head`): what it read was all it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # so that the exit's flush does not fail again
        return 141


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
    c.add_argument("--lattice", action="store_true", help="also decide each claim on the dataset doublet_lattice, "
                   "under strip theory and the doublet lattice on its ply-angle grid (key 'aerodynamics')")
    for add in (_reproduce_parser, _sweep_parser, _tailor_parser, _envelope_parser, _cite_parser):
        add(sub)
    args = parser.parse_args(argv)
    before.update({Path(f): _stamp(f) for f in getattr(args, "outputs", lambda args: [])(args) if f is not None})
    if args.command == "claims":
        from .claims import AERODYNAMICS_DATASET, evaluate, evaluate_aerodynamics, load_datasets
        rows = evaluate(load_datasets())
        if args.lattice:
            from .reproduce import load
            for r, a in zip(rows, evaluate_aerodynamics(load(AERODYNAMICS_DATASET))):
                r["aerodynamics"] = {"dataset": AERODYNAMICS_DATASET, **{k: v for k, v in a.items() if k != "name"}}
        if args.json:
            print(json.dumps(rows))
        else:
            for r in rows:
                print(f"[{r['verdict']}] {'Fig. ' * r['figure'][0].isdigit()}{r['figure']}: {r['claim']}\n    criterion: {r['criterion']}\n"
                      f"    number: {r['number']}")
                if r["context"]:
                    print(f"    context: {r['context']}")
                if r["ply_angles_all"] != r["ply_angles"]:
                    print(f"    over every computed ply angle ({r['ply_angles_all']}): {r['number_all']}")
                a = r.get("aerodynamics")
                if a and not a["decidable"]:
                    print(f"    not decidable from {a['dataset']}: {a['reason']}")
                elif a:
                    for model in ("strip", "doublet-lattice"):
                        print(f"    {a['dataset']}, {model}, phi = {a['ply_angles']}: [{a[model]['verdict']}] "
                              f"{a[model]['number']}")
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
