"""The `transgrasp` command: one subcommand per job."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from transgrasp_env.errors import TransGraspError


def _scene_from_args(args: argparse.Namespace):
    from transgrasp_env.objects import THESIS_OBJECTS
    from transgrasp_env.scene import build_scene

    return build_scene(args.seed, objects=args.objects or THESIS_OBJECTS,
                       n_distractors=args.distractors, distance_range=tuple(args.distance))


def _scene(args: argparse.Namespace) -> int:
    from transgrasp_env.scene.snapshot import write_snapshot

    scene = _scene_from_args(args)
    summary = write_snapshot(scene, args.out, args.width, args.height)
    if args.sensor == "raytraced":
        _raytraced_head_view(scene, args)
    print(f"scene seed {summary['seed']}: {len(summary['objects'])} objects on a table "
          f"{summary['table_height_m']:.2f} m high")
    _print_objects([("object", "class", f"{'distance':>9s}   position (m)")] + [
        (o["name"], o["optical_class"], f"{o['distance_m']:8.3f}m   ({o['position_m'][0]:.3f}, "
         f"{o['position_m'][1]:.3f}, {o['position_m'][2]:.3f})") for o in summary["objects"]])
    print(f"wrote {args.out / 'head_camera.png'}, {args.out / 'overview.png'}, "
          f"{args.out / 'scene.json'}")
    return 0


def _print_objects(rows: list[tuple[str, str, str]]) -> None:
    """One line per object: its name, its optical class, and what the command says of it."""
    for name, optical_class, rest in rows:
        print(f"  {name:28s} {optical_class:9s} {rest}")


def _raytraced_head_view(scene, args: argparse.Namespace) -> None:
    """head_camera.png and head_ir.png from the ray-traced Kinect, in place of MuJoCo's."""
    import imageio.v3 as iio
    import mujoco
    import numpy as np

    from transgrasp_env.sensors import KinectSensor

    data = mujoco.MjData(scene.model)
    scene.reset(data)
    with KinectSensor(scene, args.width, args.height, model="raytraced") as sensor:
        frame = sensor.capture(data, np.random.default_rng(args.seed))
    iio.imwrite(args.out / "head_camera.png", frame.rgb)
    iio.imwrite(args.out / "head_ir.png", frame.ir)


def _capture(args: argparse.Namespace) -> int:
    import imageio.v3 as iio
    import mujoco
    import numpy as np

    from perception import write_rgbd
    from transgrasp_env.sensors import KinectConfig, KinectSensor
    from transgrasp_env.sensors.preview import frame_picture

    scene = _scene_from_args(args)
    data = mujoco.MjData(scene.model)
    scene.reset(data)
    config = KinectConfig(ideal=args.ideal, model=args.sensor)
    with KinectSensor(scene, args.width, args.height, config) as sensor:
        frame = sensor.capture(data, np.random.default_rng(args.seed))
    stem = f"seed{args.seed:04d}"
    paths = write_rgbd(frame.as_rgbd(), args.out, stem)
    truth = frame.ground_truth
    iio.imwrite(args.out / f"{stem}_object_ids.png", (truth.object_ids + 1).astype(np.uint16))
    iio.imwrite(args.out / f"{stem}_preview.png", frame_picture(frame))
    print(f"captured seed {args.seed} at {args.width}x{args.height}: "
          f"{np.isnan(frame.depth).mean():.1%} of pixels without depth")
    rows = []
    for index, obj in enumerate(truth.objects):
        pixels = truth.object_ids == index
        holes = np.isnan(frame.depth[pixels]).mean() if pixels.any() else float("nan")
        rows.append((obj.name, obj.optical_class,
                     f"{int(pixels.sum()):6d} px, {holes:6.1%} without depth"))
    _print_objects(rows)
    print(f"wrote {', '.join(str(p) for p in paths.values())}, "
          f"{stem}_object_ids.png (0 = no object, i = object i-1), {stem}_preview.png")
    return 0


def _detect(args: argparse.Namespace) -> int:
    import json

    import imageio.v3 as iio

    from perception import (detect, detection_to_json, estimate_poses, estimates_to_json,
                            overlay_picture, pose_picture, read_rgbd)
    from perception.detection import DetectionConfig
    from transgrasp_env.objects import glass_pose_models

    frame = read_rgbd(args.rgb, args.depth, args.intrinsics)
    models = ()
    if args.models:
        models = glass_pose_models("all" if args.models == ["all"] else args.models)
    if args.method in ("thesis", "lysenkov"):
        detection = detect(frame.rgb, frame.depth, frame.K, method=args.method, models=models,
                           config=DetectionConfig.for_sensor(args.sensor))
    else:  # a learned one (pip install 'transgrasp[learn]')
        from transgrasp.experiments.detection_eval import detector_named

        detection = detector_named(args.method, args.sensor)(frame.rgb, frame.depth, frame.K)
    result = detection_to_json(detection)
    picture = overlay_picture(frame.rgb, detection)
    estimates = []
    if models:
        estimates = estimate_poses(frame.rgb, frame.depth, frame.K, models, method=args.pose,
                                   detection=detection)
        result["estimates"] = estimates_to_json(estimates)
        picture = pose_picture(picture, estimates, models, frame.K)
    args.out.mkdir(parents=True, exist_ok=True)
    stem = args.rgb.stem.removesuffix("_rgb")
    overlay_path = args.out / f"{stem}_{args.method}_overlay.png"
    json_path = args.out / f"{stem}_{args.method}_candidates.json"
    iio.imwrite(overlay_path, picture)
    json_path.write_text(json.dumps(result, indent=2) + "\n")
    print(f"{args.method}: {len(detection.candidates)} transparent candidates, "
          f"{len(detection.rejected)} rejected, "
          f"{1e3 * detection.timings.get('total', sum(detection.timings.values())):.0f} ms")
    for reject, reason in detection.rejected:
        x, y, w, h = reject.bbox
        print(f"  rejected region at ({x}, {y}) {w}x{h}: {reason}")
    for estimate in estimates:
        x, y, z = estimate.camera_from_object[:3, 3]
        print(f"  {estimate.model} (score {estimate.score:.2f}) at ({x:.3f}, {y:.3f}, {z:.3f}) m "
              f"in the camera frame")
    print(f"wrote {overlay_path}, {json_path}")
    return 0


def _demo(args: argparse.Namespace) -> int:
    from transgrasp.demo import run_demo

    summary = run_demo(args.seed, args.out, args.policy, args.width, args.height,
                       base_motion=args.base_motion, target=args.target,
                       target_range=None if args.target_range is None else tuple(args.target_range),
                       sensor=args.sensor, detector=args.detector)
    verdict = "success" if summary["success"] else f"failed ({summary['reason']})"
    seen = ", ".join(p["model"] for p in summary["perceived"]) or "no glass"
    print(f"seed {summary['seed']}: perceived {seen}; {summary['policy']} policy grasped "
          f"{summary['object']}: {verdict}, broken: {summary['broken']}, "
          f"{summary['duration']:.1f} s simulated; wrote {args.out / 'demo.mp4'}, "
          f"{args.out / 'demo.gif'}, {args.out / 'summary.json'}")
    return 0


def _workers(args: argparse.Namespace):
    from transgrasp.experiments.workers import Workers

    workers = Workers(ray=args.ray) if args.ray is not None else Workers(processes=args.workers)
    workers.check()
    return workers


def _run_experiment(name: str, config, run, markdown, args: argparse.Namespace) -> dict:
    """Runs (or resumes) an experiment under one progress bar over all its workers; prints
    its table and files. Without --out, its file is named by its settings."""
    from tqdm import tqdm

    out = args.out or Path(f"runs/eval/{config.default_stem}.json")
    workers = _workers(args)
    with tqdm(total=config.scenes, desc=f"{name} eval", unit="scene") as bar:
        summary = run(config, out, progress=bar.update, workers=workers, restart=args.restart)
    print(markdown(summary))
    written = sorted(p.name for p in out.parent.glob(f"{out.stem}.*") if p.suffix != ".jsonl")
    print(f"wrote {', '.join(written)} in {out.parent} (per-scene log "
          f"{out.with_suffix('.scenes.jsonl').name}: rerun to resume)")
    return summary


def _eval_detection(args: argparse.Namespace) -> int:
    from transgrasp.experiments import DetectionEvalConfig, run_detection_eval
    from transgrasp.experiments.detection_eval import markdown_table

    methods = {} if args.methods is None else {"methods": tuple(args.methods)}
    config = DetectionEvalConfig(scenes=args.scenes, seed_start=args.seed_start,
                                 width=args.width, height=args.height, sensor=args.sensor,
                                 **methods)
    _run_experiment("detection", config, run_detection_eval, markdown_table, args)
    return 0


def _eval_pose(args: argparse.Namespace) -> int:
    from transgrasp.experiments.pose_eval import PoseEvalConfig, markdown_table, run_pose_eval

    if args.bop is not None:
        return _eval_pose_bop(args)
    config = PoseEvalConfig(scenes=args.scenes, seed_start=args.seed_start,
                            objects=args.objects, methods=tuple(args.methods),
                            sensor=args.sensor, detector=args.detector or "")
    _run_experiment("pose", config, run_pose_eval, markdown_table, args)
    return 0


def _eval_pose_bop(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from transgrasp.experiments.bop_eval import BopEvalConfig, markdown_table, run_bop_eval

    config = BopEvalConfig(bop=str(args.bop), methods=tuple(args.methods))
    out = args.out or Path(f"runs/eval/pose_bop_{args.bop.resolve().name}.json")
    workers = _workers(args)
    with tqdm(total=len(config.scene_ids), desc="pose eval (BOP)", unit="scene") as bar:
        summary = run_bop_eval(config, out, progress=bar.update, workers=workers,
                               restart=args.restart)
    print(markdown_table(summary))
    print(f"wrote {out} and the BOP19 results "
          f"{', '.join(m['results'] for m in summary['methods'].values())} beside it")
    return 0


def _eval_grasp(args: argparse.Namespace) -> int:
    from transgrasp.experiments.grasp_eval import (GraspEvalConfig, markdown_table,
                                                   run_grasp_eval)

    config = GraspEvalConfig(scenes=args.scenes, seed_start=args.seed_start, poses=args.poses,
                             base_motion=args.base_motion, arm=args.arm, policy=args.policy,
                             completer=args.completer, detector=args.detector,
                             sensor=args.sensor)
    _run_experiment("grasp", config, run_grasp_eval, markdown_table, args)
    return 0


def _eval_expert(args: argparse.Namespace) -> int:
    from transgrasp.experiments.expert_eval import (ExpertEvalConfig, markdown_table,
                                                    run_expert_eval)

    config = ExpertEvalConfig(scenes=args.scenes, seed_start=args.seed_start,
                              control_mode=args.control_mode, band=args.band)
    _run_experiment("expert", config, run_expert_eval, markdown_table, args)
    return 0


def _eval_policy(args: argparse.Namespace) -> int:
    from transgrasp.experiments.policy_eval import (PolicyEvalConfig, markdown_table,
                                                    run_policy_eval)

    config = PolicyEvalConfig(models=tuple(map(str, args.model)), scenes=args.scenes,
                              seed_start=args.seed_start, band=args.band)
    _run_experiment("policy", config, run_policy_eval, markdown_table, args)
    return 0


def _eval_depth(args: argparse.Namespace) -> int:
    from transgrasp.experiments.depth_eval import (DepthEvalConfig, markdown_table,
                                                   run_depth_eval)

    config = DepthEvalConfig(scenes=args.scenes, seed_start=args.seed_start,
                             methods=tuple(args.methods), width=args.width, height=args.height,
                             sensor=args.sensor)
    _run_experiment("depth", config, run_depth_eval, markdown_table, args)
    return 0


def _dataset(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from transgrasp.dataset import DatasetConfig, kinect_config, write_dataset
    from transgrasp.dataset.generate import claim_folder

    objects = {} if args.objects is None else {"objects": tuple(args.objects)}
    config = DatasetConfig(scenes=args.scenes, views=args.views, seed_start=args.seed_start,
                           width=args.width, height=args.height,
                           kinect=kinect_config(args.kinect, args.sensor),
                           n_distractors=args.distractors,
                           **objects)
    workers = _workers(args)
    if not args.restart:
        claim_folder(config, args.out)  # before the progress bar: it may refuse
    with tqdm(total=config.scenes * config.views, desc="dataset", unit="frame") as bar:
        manifest = write_dataset(config, args.out, progress=lambda n: bar.update(n * config.views),
                                 workers=workers, restart=args.restart)
    print(f"wrote {len(manifest['scene_ids'])} scenes, {manifest['images']} images in the BOP "
          f"format to {args.out} (README.md there says what each folder holds; rerun to resume)")
    return 0


def _demos(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from transgrasp.learning.demos import DemoConfig, record_demos

    config = DemoConfig(episodes=args.episodes, seed_start=args.seed_start,
                        control_mode=args.control_mode, obs_mode=args.obs_mode, band=args.band,
                        width=args.width, height=args.height, noise=args.noise)
    with tqdm(total=config.episodes, desc="demos", unit="episode") as bar:
        summary = record_demos(config, args.out, bar.update, restart=args.restart)
    print(f"{summary['dataset_id']}: {summary['episodes']} episodes ({summary['lifted']} lifted, "
          f"{summary['steps']} steps; {summary['no_grasp_found']} scenes without a grasp not "
          f"recorded) in {args.out}: minari.load_dataset({summary['dataset_id']!r}) with "
          f"MINARI_DATASETS_PATH={args.out} (rerun to resume)")
    return 0


def _add_demos_command(commands) -> None:
    """`demos`: the scripted expert's episodes as a Minari data set."""
    demos = commands.add_parser(
        "demos", help="record the scripted expert's episodes as a Minari data set "
                      "(pip install 'transgrasp[learn]')")
    demos.add_argument("--episodes", type=int, default=100)
    demos.add_argument("--seed-start", type=int, default=250000)
    demos.add_argument("--control-mode", default="ee_delta",
                       choices=["ee_delta", "base_ee_delta", "joint_pos"])
    demos.add_argument("--obs-mode", default="state", choices=["state", "rgbd"])
    demos.add_argument("--band", default="near_middle", choices=["near_middle", "near"],
                       help="the task: the nearest glass 0.45-0.9 m out, or the beaker "
                            "0.35-0.5 m out")
    demos.add_argument("--width", type=int, default=160, help="rgbd image width")
    demos.add_argument("--height", type=int, default=120, help="rgbd image height")
    demos.add_argument("--noise", type=float, default=0.0, metavar="SIGMA",
                       help="DART: Gaussian noise (σ, action units) run on the arm's action "
                            "entries; the set records the expert's own actions (default 0)")
    demos.add_argument("--out", type=Path, default=Path("runs/demos"),
                       help="Minari's local store to write into (MINARI_DATASETS_PATH)")
    demos.add_argument("--restart", action="store_true",
                       help="discard the set recorded at --out and start afresh")
    demos.set_defaults(run=_demos)


def _compare(args: argparse.Namespace) -> int:
    from transgrasp.compare import compare

    print(compare(args.cards), end="")
    return 0


def _add_worker_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--restart", action="store_true",
                        help="discard what an earlier run logged at --out and start afresh "
                             "(a rerun resumes it only under the same settings)")
    parser.add_argument("--workers", type=int, default=1, metavar="N",
                        help="local processes, this one included (results are the same for any "
                             "number)")
    parser.add_argument("--ray", nargs="?", const="", default=None, metavar="ADDRESS",
                        help="run the scenes as Ray tasks, on the cluster at ADDRESS or a local "
                             "instance (pip install 'transgrasp[ray]')")


def _add_output_arguments(parser: argparse.ArgumentParser, run, out_help: str) -> None:
    """An experiment's --out (its results JSON), --restart and workers, and what runs it."""
    parser.add_argument("--out", type=Path, default=None, help=out_help)
    _add_worker_arguments(parser)
    parser.set_defaults(run=run)


def _add_run_arguments(parser: argparse.ArgumentParser, seed_start: int,
                       size: bool = True) -> None:
    """--scenes and --seed-start of an experiment (and its frames' --width and --height)."""
    parser.add_argument("--scenes", type=int, default=60)
    parser.add_argument("--seed-start", type=int, default=seed_start)
    _add_sensor_argument(parser)
    if size:
        parser.add_argument("--width", type=int, default=640)
        parser.add_argument("--height", type=int, default=480)


def _add_sensor_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--sensor", default="fast", choices=["fast", "raytraced"],
                        help="the Kinect model: fast (rules on MuJoCo's renders) or raytraced "
                             "(Mitsuba 3 traces the projector's dots: pip install "
                             "'transgrasp[raytrace]')")


def _add_scene_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--objects", nargs="*", metavar="NAME_OR_FILE",
                        help="glassware names or .toml files (default: the thesis's five)")
    parser.add_argument("--distractors", type=int, default=3, help="number of opaque distractors")
    _add_sensor_argument(parser)
    parser.add_argument("--distance", type=float, nargs=2, default=[0.45, 1.0],
                        metavar=("NEAR", "FAR"), help="object distance range from the robot (m)")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="transgrasp", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    scene = commands.add_parser("scene", help="build a seeded scene, render it, list what is in it")
    _add_scene_arguments(scene)
    scene.add_argument("--out", type=Path, default=Path("runs/scene"))
    scene.set_defaults(run=_scene)
    capture = commands.add_parser(
        "capture", help="record one head-Kinect frame of a seeded scene (PNG + 16-bit depth + K)")
    _add_scene_arguments(capture)
    capture.add_argument("--out", type=Path, default=Path("runs/frames"))
    capture.add_argument("--ideal", action="store_true", help="switch every sensor effect off")
    capture.set_defaults(run=_capture)
    _add_frame_commands(commands)
    _add_eval_commands(commands)
    _add_dataset_command(commands)
    _add_demos_command(commands)
    _add_train_command(commands)
    compare = commands.add_parser(
        "compare", help="results cards (an experiment's summary JSON) side by side")
    compare.add_argument("cards", nargs="+", type=Path, metavar="CARD")
    compare.set_defaults(run=_compare)
    return parser


def _add_frame_commands(commands) -> None:
    """`detect` (one recorded frame) and `demo` (one grasp episode)."""
    detect = commands.add_parser(
        "detect", help="find transparent objects in one RGB-D frame (simulated or a real Kinect's)")
    detect.add_argument("--rgb", type=Path, required=True, help="colour PNG")
    detect.add_argument("--depth", type=Path, required=True,
                        help="16-bit depth PNG in millimetres, 0 = no reading")
    detect.add_argument("--intrinsics", type=Path, required=True, help='JSON with "K" (3x3)')
    detect.add_argument("--method", default="thesis",
                        choices=["thesis", "lysenkov", "learned_rgb", "learned_rgbd",
                                 "learned_rgb_models", "learned_rgbd_models", "lda"],
                        help="the thesis method (RGB-D), Lysenkov's baseline, or a learned one "
                             "(pip install 'transgrasp[learn]'; docs/learning.md)")
    detect.add_argument("--sensor", default="fast", choices=["fast", "raytraced"],
                        help="use the thesis method's thresholds as tuned on this Kinect "
                             "model's frames (DetectionConfig.for_sensor)")
    detect.add_argument("--models", nargs="+", default=[], metavar="OBJECT",
                        help="glass objects that may be in view (library names or object "
                             "files, or 'all' for every glass object of the library): the "
                             "thesis method then splits overlapping glass and rejects "
                             "silhouettes none of them fits, and each one found is recognised "
                             "and its pose estimated")
    detect.add_argument("--pose", default="ours", choices=["ours", "thesis"],
                        help="pose estimator used with --models")
    detect.add_argument("--out", type=Path, default=Path("runs/detect"))
    detect.set_defaults(run=_detect)

    demo = commands.add_parser(
        "demo", help="one headless grasp episode, perception in the loop: video + summary JSON")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--out", type=Path, default=Path("runs/demo"))
    demo.add_argument("--base-motion", action="store_true",
                      help="let the robot drive round the table and use either arm")
    demo.add_argument("--target", default="nearest",
                      help="the glass object to grasp (default: the nearest)")
    demo.add_argument("--target-range", type=float, nargs=2, default=None, metavar=("NEAR", "FAR"),
                      help="stand the target this far from the robot (m)")
    demo.add_argument("--policy", default="perception",
                      help="perception: grasp what the Kinect saw (default); oracle: plan from "
                           "true poses; or your policies.GraspPolicy as FILE.py:factory")
    demo.add_argument("--detector", default="", metavar="NAME|FILE.py:factory",
                      help="the perception policy finds glass with this in place of the thesis "
                           "method: learned_rgb, learned_rgbd, learned_rgb_models, "
                           "learned_rgbd_models, lda (docs/learning.md), or yours")
    _add_sensor_argument(demo)
    demo.add_argument("--width", type=int, default=640, help="video width (px)")
    demo.add_argument("--height", type=int, default=480, help="video height (px)")
    demo.set_defaults(run=_demo)


def _add_eval_commands(commands) -> None:
    """`eval detection | pose | depth | grasp`: the thesis's experiments, and depth completion."""
    evaluate = commands.add_parser("eval", help="headless experiments behind the thesis's tables")
    experiments = evaluate.add_subparsers(dest="experiment", required=True)
    detection = experiments.add_parser("detection", help="Table 6.1: recall and precision")
    _add_run_arguments(detection, 1000)
    detection.add_argument("--methods", nargs="+", default=None,
                           help="thesis_as_written (the thesis's recipe as published), thesis "
                                "(ours, model-free), thesis_models (ours, given the glass "
                                "objects' models), lysenkov (default: all four), or your "
                                "perception.Detector as FILE.py:factory or module:factory")
    _add_output_arguments(detection, _eval_detection, "results JSON (default runs/eval/"
                          "detection_seeds_<S>[_<methods>][_<W>x<H>].json: each setting its "
                          "own log)")
    pose = experiments.add_parser(
        "pose", help="thesis ch. 4: recognition and pose of the glass objects vs ground truth")
    _add_run_arguments(pose, 1000, size=False)
    pose.add_argument("--objects", default="all-glass", choices=["thesis", "all-glass"],
                      help="the models recognition chooses among")
    pose.add_argument("--methods", nargs="+", default=["ours", "thesis"],
                      help="ours, thesis, or your perception.PoseEstimator as FILE.py:factory "
                           "or module:factory (default: ours thesis)")
    pose.add_argument("--detector", default=None, metavar="NAME|FILE.py:factory",
                      help="the candidates' detector: a learned one (learned_rgbd_models, ...; "
                           "its ray-traced model with --sensor raytraced) or your "
                           "perception.Detector (default: the thesis method with the models)")
    pose.add_argument("--bop", type=Path, default=None, metavar="DIR",
                      help="run on a BOP-format set instead (ours from `transgrasp dataset`, "
                           "or another): BOP19 results CSVs, AR_MSSD / AR_MSPD, 2 cm recall")
    _add_output_arguments(pose, _eval_pose, "results JSON (default "
                          "runs/eval/pose_seeds_<S>[...].json: each setting its own log)")
    depth = experiments.add_parser(
        "depth", help="depth completion of glass against the ideal depth (TransCG's metrics)")
    _add_run_arguments(depth, 1000)
    depth.add_argument("--methods", nargs="+", default=["raw", "nearest", "inpaint"],
                       help="raw (the Kinect's depth), nearest, inpaint, or your "
                            "perception.DepthCompleter as FILE.py:factory or module:factory")
    _add_output_arguments(depth, _eval_depth,
                          "results JSON (default runs/eval/depth_seeds_<S>[...].json)")
    grasp = experiments.add_parser(
        "grasp", help="Table 6.2: grasp success of the recognised object, by distance")
    grasp.add_argument("--poses", default="perceived", choices=["perceived", "truth"],
                       help="grasp from what the Kinect saw, or from ground truth (the oracle)")
    grasp.add_argument("--scenes", type=int, default=540,
                       help="placements, cycled over the three targets and three bands")
    grasp.add_argument("--seed-start", type=int, default=0)
    _add_sensor_argument(grasp)
    grasp.add_argument("--base-motion", action="store_true",
                       help="let the base drive round the table (default: the thesis's fixed base)")
    grasp.add_argument("--arm", default="right", choices=["right", "left", "auto"],
                       help="the arm that grasps ('auto': whichever reaches)")
    grasp.add_argument("--completer", default="", metavar="NAME|FILE.py:factory",
                       help="the perception policy plans round obstacles read from depth "
                            "completed by this (nearest, inpaint, learned, or your "
                            "DepthCompleter)")
    grasp.add_argument("--detector", default="", metavar="NAME|FILE.py:factory",
                       help="the perception policy finds glass with this in place of the "
                            "thesis method (learned_rgb, learned_rgbd, learned_rgb_models, "
                            "learned_rgbd_models, lda, or your Detector)")
    grasp.add_argument("--policy", default="", metavar="FILE.py:factory",
                       help="your policies.GraspPolicy in place of the perception policy "
                            "(its factory is called with target=, arm=, base_motion=)")
    _add_output_arguments(grasp, _eval_grasp, "results JSON (default runs/eval/grasp_<poses>"
                          "[_left_arm|_either_arm][_base_motion]_seeds_<S>.json: each setting "
                          "its own log to resume)")
    expert = experiments.add_parser(
        "expert", help="the scripted expert's low-level grasps against the grasp_pose oracle")
    expert.add_argument("--scenes", type=int, default=100)
    expert.add_argument("--seed-start", type=int, default=240000)
    expert.add_argument("--control-mode", default="ee_delta",
                        choices=["ee_delta", "base_ee_delta", "joint_pos"])
    expert.add_argument("--band", default="near_middle", choices=["near_middle", "near"])
    _add_output_arguments(expert, _eval_expert,
                          "results JSON (default runs/eval/expert_<mode>_<band>_seeds_<S>.json)")
    policy = experiments.add_parser(
        "policy", help="a behaviour-cloned policy (transgrasp train bc) on the learning task")
    policy.add_argument("--model", type=Path, nargs="+", required=True,
                        help="the cloned policy (.pt), or several: an ensemble, their mean action")
    policy.add_argument("--scenes", type=int, default=100)
    policy.add_argument("--seed-start", type=int, default=270000)
    policy.add_argument("--band", default="near_middle", choices=["near_middle", "near"])
    _add_output_arguments(policy, _eval_policy,
                          "results JSON (default runs/eval/policy_<model>_<band>_seeds_<S>.json)")


def _add_dataset_command(commands) -> None:
    """`dataset`: a BOP-format data set."""
    dataset = commands.add_parser(
        "dataset", help="write a transparent-object RGB-D data set in the BOP format")
    dataset.add_argument("--scenes", type=int, default=20)
    dataset.add_argument("--views", type=int, default=4,
                         help="images per scene: the start pose, then stands round the table")
    dataset.add_argument("--seed-start", type=int, default=0)
    dataset.add_argument("--out", type=Path, default=Path("runs/dataset"))
    dataset.add_argument("--kinect", default="default", metavar="default|ideal|FILE.json",
                         help="the sensor model's settings: the defaults, every effect off, or "
                              "a JSON object of KinectConfig fields")
    _add_sensor_argument(dataset)
    dataset.add_argument("--objects", nargs="+", default=None, metavar="NAME_OR_FILE",
                         help="the objects of every scene (default: the thesis's five glasses)")
    dataset.add_argument("--distractors", type=int, default=3,
                         help="opaque objects drawn from the library per scene")
    dataset.add_argument("--width", type=int, default=640)
    dataset.add_argument("--height", type=int, default=480)
    _add_worker_arguments(dataset)
    dataset.set_defaults(run=_dataset)


def _train(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    if args.model == "bc":
        return _train_bc(args)
    if len(args.data) != 1:
        raise ValueError(f"train {args.model} reads one data set, got --data {args.data}")
    args.data = args.data[0]
    if args.model == "lda":
        return _train_lda(args)
    from transgrasp.learning.train import TrainConfig, train

    inputs = args.inputs or ("rgb" if args.model == "segmenter" else "completion")
    config = TrainConfig(kind=args.model, inputs=inputs, steps=args.steps or 1500,
                         batch=args.batch or 8, learning_rate=args.learning_rate or 3e-3,
                         seed=args.seed,
                         validation_share=args.validation_share,
                         checkpoint_every=args.checkpoint_every, init=args.init)
    if not (args.data / "dataset.json").is_file():
        raise ValueError(f"--data {args.data} is no data set (no dataset.json): write one with "
                         f"`transgrasp dataset` (docs/learning.md)")
    with tqdm(desc="reading the set", unit="image") as reading, \
            tqdm(total=config.steps, desc=f"training {args.model} ({inputs})", unit="step") as bar:
        def progress(step: int, loss: float) -> None:
            bar.n = step
            bar.set_postfix(loss=f"{loss:.4f}", refresh=False)
            bar.refresh()

        card = train(config, args.data, args.out, progress, reading.update, args.minutes,
                     args.restart, command=" ".join(["transgrasp", *sys.argv[1:]]))
    last = card["history"][-1] if card["history"] else None
    if card["step"] < config.steps:
        print(f"stopped at step {card['step']} of {config.steps} after --minutes "
              f"{args.minutes}: rerun the same command to resume from {args.out}.checkpoint")
        return 0
    print(f"trained {args.model} ({inputs}) for {card['step']} steps in "
          f"{card['seconds'] / 60:.1f} min on {card['frames']['training']} frames: validation "
          f"loss {last['validation_loss']:.4f}; wrote {args.out} and its curve "
          f"{args.out.with_suffix('.png')}")
    return 0


def _train_lda(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from transgrasp.learning.lda_training import LdaConfig, fit_lda

    if args.out.suffix != ".npz":
        raise ValueError(f"an LDA model is an .npz file, got --out {args.out}")
    config = LdaConfig(seed=args.seed, validation_share=args.validation_share)
    with tqdm(desc="dense SIFT", unit="frame") as bar:
        card = fit_lda(config, args.data, args.out, bar.update,
                       command=" ".join(["transgrasp", *sys.argv[1:]]))
    scores = card["validation_patches"]
    print(f"fitted LDA ({config.topics} topics) in {card['seconds'] / 60:.1f} min: held-out "
          f"patches glass recall {scores['glass_recall']:.1%}, precision "
          f"{scores['glass_precision']:.1%}; wrote {args.out}")
    return 0


def _train_bc(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from transgrasp.learning.bc import BCConfig, train_bc

    config = BCConfig(steps=args.steps or 20000, batch=args.batch or 256,
                      learning_rate=args.learning_rate or 1e-3, seed=args.seed,
                      validation_share=args.validation_share,
                      checkpoint_every=args.checkpoint_every)
    with tqdm(total=config.steps, desc="training bc", unit="step") as bar:
        def progress(step: int, loss: float) -> None:
            bar.n = step
            bar.set_postfix(loss=f"{loss:.4f}", refresh=False)
            bar.refresh()

        card = train_bc(config, args.data, args.out, progress, args.restart,
                        command=" ".join(["transgrasp", *sys.argv[1:]]))
    last = card["history"][-1]
    print(f"cloned {card['episodes']['training']} lifted episodes ({card['transitions']} steps) "
          f"in {card['seconds'] / 60:.1f} min: loss {last['loss']:.4f}, validation "
          f"{last['validation_loss']:.4f}; wrote {args.out} (evaluate: transgrasp eval policy "
          f"--model {args.out})")
    return 0


def _add_train_command(commands) -> None:
    """`train`: a learned segmenter or depth completer from a data set."""
    parser = commands.add_parser(
        "train", help="train a learned glass segmenter or depth completer on a data set "
                      "(pip install 'transgrasp[learn]')")
    parser.add_argument("model", choices=["segmenter", "completer", "lda", "bc"],
                        help="a U-Net glass segmenter, a U-Net depth completer, the "
                             "thesis's LDA patch detector, or a behaviour-cloned policy")
    parser.add_argument("--data", type=Path, required=True, nargs="+",
                        help="a set `transgrasp dataset` wrote (bc: Minari stores "
                             "`transgrasp demos` wrote, one or more)")
    parser.add_argument("--out", type=Path, required=True,
                        help="the model file to write (.pt; .npz for lda)")
    parser.add_argument("--inputs", choices=["rgb", "rgbd", "completion"], default=None,
                        help="the segmenter's: colour (rgb, default) or colour and depth (rgbd)")
    parser.add_argument("--steps", type=int, default=None,
                        help="default 1500 (segmenter, completer), 20000 (bc)")
    parser.add_argument("--batch", type=int, default=None, help="default 8 (U-Nets), 256 (bc)")
    parser.add_argument("--learning-rate", type=float, default=None,
                        help="default 3e-3 (U-Nets), 1e-3 (bc)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--validation-share", type=float, default=0.05,
                        help="share of the scenes held out to validate on")
    parser.add_argument("--checkpoint-every", type=int, default=100, metavar="STEPS")
    parser.add_argument("--init", default=None, metavar="MODEL",
                        help="start from this model's weights (a .pt file or a shipped name, "
                             "e.g. segmenter_rgbd): fine-tune it on --data")
    parser.add_argument("--minutes", type=float, default=None,
                        help="stop after about so long (at a checkpoint); rerun to resume")
    parser.add_argument("--restart", action="store_true",
                        help="discard the checkpoint at OUT.checkpoint and train afresh")
    parser.set_defaults(run=_train)


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (TransGraspError, ValueError) as exc:
        print(f"transgrasp {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
