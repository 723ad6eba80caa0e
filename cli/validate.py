"""``producedem validate``: run the thesis's validation experiments and write a report."""

from __future__ import annotations


def register(sub) -> None:
    p = sub.add_parser(
        "validate", help="run the thesis's validation experiments and write a report",
        description="Run the drop tests, the rotating drum (200 and 400 mm) and the vibration "
                    "box (structured, random; clumps and spheres) with the plugin defaults, "
                    "write each run's netCDF file and report.md with PNG plots comparing the "
                    "mean bruise per apple with the thesis (SPEC.md section 8).")
    p.add_argument("--quick", action="store_true",
                   help="a few fruit for a fraction of a second (about a minute; the numbers "
                        "are not comparable with the thesis)")
    p.add_argument("--output-dir", default="validation", metavar="DIR",
                   help="folder for the results files and report.md (default: ./validation)")
    p.add_argument("--only", metavar="CASE[,CASE...]",
                   help="run only these cases (e.g. drum-200,box-random)")
    p.add_argument("--reuse", action="store_true",
                   help="take a case's results file already in DIR when it finished with "
                        "exactly the case's configuration and this producedem version")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bars")
    p.set_defaults(func=run)


def command_line(args) -> str:
    """The command as typed, for the report."""
    parts = ["producedem", "validate"]
    if args.quick:
        parts.append("--quick")
    parts += ["--output-dir", str(args.output_dir)]
    if args.only:
        parts += ["--only", args.only]
    if args.reuse:
        parts.append("--reuse")
    if args.quiet:
        parts.append("--quiet")
    return " ".join(parts)


def run(args) -> int:
    from producedem.validation.report import validate

    only = [s.strip() for s in args.only.split(",") if s.strip()] if args.only else None
    path, outcomes = validate(args.output_dir, quick=args.quick, progress=not args.quiet,
                              only=only, command=command_line(args), reuse=args.reuse)
    print(f"report written to {path}")
    return 0 if all(o.ok for o in outcomes) else 1
