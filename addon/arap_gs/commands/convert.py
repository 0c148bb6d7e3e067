"""``convert IN OUT [--sh-degree D]``: rewrites a splat scene in another format.

Every format load_splats reads comes in (PLY, compressed PLY, .splat, SPZ, SOG, glTF: by
its contents); OUT's name picks the format written (``.ply``, ``.compressed.ply``, ``.splat``,
``.spz``, ``.sog``, ``FOLDER/meta.json`` for a SOG folder, ``.glb`` or ``.gltf``) unless
``--format`` says.
"""

import json
import time

from ._util import StageProgress, add_max_gaussians, check_output_path


def add_parser(sub):
    p = sub.add_parser("convert", help="convert a splat scene between PLY, compressed PLY, .splat, SPZ, SOG and glTF",
                       description="Reads IN in any supported format (recognised by its contents) and writes OUT "
                                   "in the format its name asks for. The input is never modified; OUT appears "
                                   "only once complete.")
    p.add_argument("input", metavar="IN")
    p.add_argument("output", metavar="OUT")
    p.add_argument("--format", choices=["ply", "compressed-ply", "splat", "spz", "sog", "gltf"],
                   help="the output format (default: from OUT's name)")
    p.add_argument("--sh-degree", metavar="D", type=int, help="write at most SH degree D (0-3)")
    p.add_argument("--lod-level", metavar="L", type=int, help="SOG level-of-detail sets: the level to read "
                                                              "(default the finest)")
    p.add_argument("--spz-version", metavar="V", type=int, default=4, choices=[3, 4], help="SPZ version (4)")
    p.add_argument("--gltf-rotation", choices=["float", "short"], default="float",
                   help="glTF output: quaternions as floats (exact) or normalized 16-bit integers (float)")
    p.add_argument("--gltf-compression", choices=["none", "spz"], default="none",
                   help="glTF output: the splats as one SPZ blob (draft KHR_gaussian_splatting_compression_spz_2)")
    p.add_argument("--ascii", action="store_true", help="PLY output: write ASCII")
    p.add_argument("--drop-nonfinite", action="store_true", help="drop Gaussians with NaN/Inf values")
    add_max_gaussians(p)
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    return p


def run(args):
    from ..scene import load_splats, save_splats

    check_output_path(args.output, args.input)
    progress = StageProgress(args.quiet)
    t0 = time.perf_counter()
    progress.message(f"reading {args.input}")
    scene, read = load_splats(args.input, drop_nonfinite=args.drop_nonfinite, lod_level=args.lod_level,
                              max_gaussians=args.max_gaussians,
                              return_info=True)
    t_read = time.perf_counter() - t0
    progress.message(f"{scene.count} Gaussians, SH degree {scene.sh_degree} ({read['detail'] or read['format']})")
    t1 = time.perf_counter()
    save_splats(scene, args.output, format=args.format, sh_degree=args.sh_degree, ascii=args.ascii,
                spz_version=args.spz_version, gltf_rotation=args.gltf_rotation,
                gltf_compression=args.gltf_compression)
    print(json.dumps({"input": {"path": args.input, "format": read["format"], "detail": read["detail"],
                                "dropped_nonfinite": read["dropped_nonfinite"], "lod_levels": read["lod_levels"]},
                      "output": {"path": args.output, "format": args.format or _output_format(args.output)},
                      "count": scene.count, "sh_degree": scene.sh_degree,
                      "timings_s": {"read": t_read, "write": time.perf_counter() - t1}}, indent=2))
    return 0


def _output_format(path):
    from ..native import core

    return core().scene_format_for_output(path)
