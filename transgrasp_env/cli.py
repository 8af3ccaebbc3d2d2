"""The `transgrasp` command: one subcommand per job."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from transgrasp_env.errors import TransGraspError


def _scene(args: argparse.Namespace) -> int:
    from transgrasp_env.objects import THESIS_OBJECTS
    from transgrasp_env.scene import build_scene
    from transgrasp_env.scene.snapshot import write_snapshot

    scene = build_scene(args.seed, objects=args.objects or THESIS_OBJECTS,
                        n_distractors=args.distractors, distance_range=tuple(args.distance))
    summary = write_snapshot(scene, args.out, args.width, args.height)
    print(f"scene seed {summary['seed']}: {len(summary['objects'])} objects on a table "
          f"{summary['table_height_m']:.2f} m high")
    print(f"  {'object':28s} {'class':9s} {'distance':>9s}   position (m)")
    for o in summary["objects"]:
        x, y, z = o["position_m"]
        print(f"  {o['name']:28s} {o['optical_class']:9s} {o['distance_m']:8.3f}m   "
              f"({x:.3f}, {y:.3f}, {z:.3f})")
    print(f"wrote {args.out / 'head_camera.png'}, {args.out / 'overview.png'}, "
          f"{args.out / 'scene.json'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="transgrasp", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    scene = commands.add_parser("scene", help="build a seeded scene, render it, list what is in it")
    scene.add_argument("--seed", type=int, default=0)
    scene.add_argument("--out", type=Path, default=Path("runs/scene"))
    scene.add_argument("--objects", nargs="*", metavar="NAME_OR_FILE",
                       help="glassware names or .toml files (default: the thesis's five)")
    scene.add_argument("--distractors", type=int, default=3, help="number of opaque distractors")
    scene.add_argument("--distance", type=float, nargs=2, default=[0.45, 1.0],
                       metavar=("NEAR", "FAR"), help="object distance range from the robot (m)")
    scene.add_argument("--width", type=int, default=640)
    scene.add_argument("--height", type=int, default=480)
    scene.set_defaults(run=_scene)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except TransGraspError as exc:
        print(f"transgrasp {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
