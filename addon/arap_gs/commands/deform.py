"""``deform SCENE --recipe EDIT.json -o OUT [--report REPORT.json]``: one ARAP edit (any splat format in and out)."""

import time

from ._util import StageProgress, add_max_gaussians, check_output_path, write_json


def add_parser(sub):
    p = sub.add_parser("deform", help="apply an edit recipe (handles, anchors, parameters) to a scene",
                       description="Deforms SCENE.ply as rigidly as possible so that its handles reach their "
                                   "targets, and writes the result (the input is never modified).")
    p.add_argument("scene", metavar="SCENE", help="a splat scene: PLY, compressed PLY, .splat, SPZ, SOG or glTF")
    p.add_argument("--recipe", required=True, metavar="EDIT.json", help="the edit (see docs/recipes.md)")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="the edited scene; its name picks the format (.ply, .compressed.ply, .splat, .spz, .sog, .glb, .gltf)")
    p.add_argument("--report", metavar="REPORT.json", help="write parameters, timings, energies and counts")
    p.add_argument("--drop-nonfinite", action="store_true", help="drop Gaussians with NaN/Inf values")
    add_max_gaussians(p)
    p.add_argument("--ascii", action="store_true", help="PLY output: write ASCII")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    return p


def run(args):
    from ..deformation import Deformer, parse_recipe
    from ..scene import load_splats, save_splats

    check_output_path(args.output, args.scene, args.recipe)
    if args.report:
        check_output_path(args.report, args.scene, args.recipe, args.output)
    progress = StageProgress(args.quiet)
    t0 = time.perf_counter()
    recipe = parse_recipe(args.recipe)  # checked before the scene is loaded; the Deformer takes it as it is
    progress.message(f"loading {args.scene}")
    scene, read = load_splats(args.scene, drop_nonfinite=args.drop_nonfinite, return_info=True,
                              max_gaussians=args.max_gaussians)
    t_load = time.perf_counter() - t0
    progress.message(f"{scene.count} Gaussians, SH degree {scene.sh_degree}")

    deformer = Deformer(scene, recipe, progress)
    deformer.solve()
    deformer.apply(scene)  # in place: the file on disk is the original
    t_save = time.perf_counter()
    progress.message(f"writing {args.output}")
    save_splats(scene, args.output, ascii=args.ascii)
    report = deformer.report()
    report["input"] = {"path": args.scene, "format": read["format"], "detail": read["detail"],
                       "dropped_nonfinite": read["dropped_nonfinite"]}
    report["output"] = args.output
    report["timings_s"]["load"] = t_load
    report["timings_s"]["save"] = time.perf_counter() - t_save
    report["timings_s"]["total"] = time.perf_counter() - t0
    for warning in report.get("warnings", []):
        progress.message(f"warning: {warning}")
    progress.message(f"moved {report['moved_gaussians']} Gaussians; energy {report['initial_energy']:.4g} -> "
                     f"{report['energy'][-1] if report['energy'] else report['initial_energy']:.4g} "
                     f"in {report['iterations']} iterations")
    if args.report:
        write_json(args.report, report)
    return 0
