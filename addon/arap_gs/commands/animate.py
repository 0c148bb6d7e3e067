"""``animate SCENE --track TRACK.json -o frames/NAME_####.EXT``: every frame of an animated edit as a splat
file (or ``--bake FOLDER``: into a bake cache), here or on a Dask cluster (``--scheduler``); docs/animation.md."""

from ._util import StageProgress, add_max_gaussians, check_output_path, write_json


def add_parser(sub):
    p = sub.add_parser("animate", help="write every frame of an animated edit (a track) as numbered splat files",
                       description="Solves each frame of TRACK.json on SCENE (the rest scene the track was made "
                                   "for) and writes it to the output pattern, the run of # replaced by the frame "
                                   "number. A frame already written is skipped (files appear only once complete), "
                                   "so an interrupted run resumes. The input is never modified.")
    p.add_argument("scene", metavar="SCENE", help="the rest scene: PLY, compressed PLY, .splat, SPZ, SOG or glTF")
    p.add_argument("--track", required=True, metavar="TRACK.json", help="the animated edit (docs/animation.md)")
    out = p.add_mutually_exclusive_group(required=True)
    out.add_argument("-o", "--output", metavar="NAME_####.EXT",
                     help="numbered outputs; the extension picks the format (.ply, .compressed.ply, .splat, .spz, .sog, .glb, .gltf)")
    out.add_argument("--bake", metavar="FOLDER", help="bake into this bake cache folder instead of writing splat files")
    p.add_argument("--start", type=int, metavar="FRAME", help="first frame to make (default: the track's first)")
    p.add_argument("--end", type=int, metavar="FRAME", help="last frame to make (default: the track's last)")
    p.add_argument("--step", type=int, default=1, metavar="N", help="make every N-th frame from --start (1)")
    p.add_argument("--overwrite", action="store_true", help="make frames whose file exists again")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run the frames as tasks of this Dask cluster; its workers must see SCENE and the output "
                        "folder at the same paths")
    p.add_argument("--connect-timeout", type=float, default=10.0, metavar="S",
                   help="seconds to wait for the scheduler to answer (10)")
    p.add_argument("--skip-scene-check", action="store_true",
                   help="apply the track to SCENE even if its SHA-256 is not the track's rest scene's")
    p.add_argument("--report", metavar="REPORT.json", help="write what was done: each frame, its times and worker")
    p.add_argument("--ascii", action="store_true", help="PLY output: write ASCII")
    p.add_argument("--spz-version", type=int, default=4, choices=[3, 4], metavar="V", help="SPZ version (4)")
    add_max_gaussians(p)
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    return p


def run(args):
    from ..animation import Track, animate, bake, select_frames

    if args.bake and (args.overwrite or args.ascii):
        raise ValueError("--overwrite and --ascii are for -o outputs; a bake redoes exactly the frames that are not "
                         "complete for this track (free the bake folder to make all again)")
    if args.connect_timeout <= 0:
        raise ValueError(f"--connect-timeout: must be > 0, got {args.connect_timeout:g}")
    if args.report:
        check_output_path(args.report, args.scene, args.track)
    progress = StageProgress(args.quiet)
    track = Track.load(args.track)  # checked before the scene is loaded
    frames = select_frames(track.frames, args.start, args.end, args.step)
    if not frames:
        raise ValueError(f"{args.track}: no frame of the track ({min(track.frames)}..{max(track.frames)}) is in "
                         f"--start {args.start} --end {args.end} --step {args.step}")
    where = args.output or args.bake
    progress.message(f"{len(frames)} frames ({frames[0]}..{frames[-1]}) of {args.track} -> {where}"
                     + (f" on {args.scheduler}" if args.scheduler else ""))

    def on_frame(event):
        progress.message(f"frame {event['frame']} ({event['done']}/{event['total']}): solved in "
                         f"{event['solve_s']:.2f} s, written in {event['write_s']:.2f} s"
                         + (f" by {event['worker']}" if args.scheduler else "")
                         + f"; about {event['seconds_left']:.0f} s left")

    options = dict(frames=frames, scheduler=args.scheduler, progress=on_frame, check_scene=not args.skip_scene_check,
                   connect_timeout=args.connect_timeout, max_gaussians=args.max_gaussians)
    if args.bake:
        report = bake(args.scene, track, args.bake, **options)
    else:
        report = animate(args.scene, track, args.output, overwrite=args.overwrite, ascii=args.ascii,
                         spz_version=args.spz_version, **options)
    if report["skipped"]:
        progress.message(f"{len(report['skipped'])} frames were already complete")
    made = len(report["frames"])
    rate = f" ({report['frames_per_s']:.2f} frames/s)" if report["frames_per_s"] else ""
    progress.message(f"made {made} frames in {report['seconds']:.2f} s{rate}")
    if args.report:
        write_json(args.report, report)
    return 0
