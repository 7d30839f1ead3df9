"""The study's set-up at the robot's scale: two shelves (8 glass places), a table with a scale, a glass.

Places are the human set-up of `kinegen.data.surrogate` mapped about the right shoulder:
p_robot = shoulder_robot + S (p_human - shoulder_human), S = diag(reach_scale, lateral_scale,
reach_scale), so the iCub's shorter arm sees the same geometry shrunk. A person reaches the far
shelf by turning and stepping; the standing iCub cannot, hence the separate lateral scale. Both
scales are reported with every replay.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from kinegen.data.surrogate import SCALE_POSITION, SHELF_POSITIONS

INERT = dict(contype=0, conaffinity=0)  # kinematic replay: nothing collides


@dataclass(frozen=True)
class Place:
    """Where the glass stands (centre of the glass, world frame) and what it stands on."""
    name: str
    centre: np.ndarray
    support_z: float          # top of the board or the scale under the glass
    front_x: float | None     # shelf front edge (None for the scale): the path must clear it
    ceiling_z: float | None   # underside of the board above (None if open)


def human_places() -> dict[str, np.ndarray]:
    """Glass positions of the human set-up (m): 'A-lower-left', ..., 'scale'."""
    places = {f"{shelf}-{level}-{place}": xyz for shelf, level, place, xyz in SHELF_POSITIONS}
    places["scale"] = SCALE_POSITION
    return places


def robot_places(cfg, shoulder: np.ndarray) -> dict[str, Place]:
    """The set-up mapped onto the robot; boards and the scale sit under the glass."""
    s, anchor = float(cfg.reach_scale), np.asarray(cfg.human_shoulder, float)
    scale = np.array([s, float(cfg.lateral_scale), s])
    half_h, depth = cfg.glass.height / 2, cfg.shelf.depth
    levels = sorted({round(float(p[2]), 6) for n, p in human_places().items() if n != "scale"})
    gap = s * (levels[1] - levels[0]) if len(levels) > 1 else None
    out = {}
    for name, p in human_places().items():
        c = shoulder + scale * (np.asarray(p, float) - anchor)
        if name == "scale":
            out[name] = Place(name, c, c[2] - half_h, None, None)
        else:
            upper = name.split("-")[1] == "upper"
            ceiling = None if upper or gap is None else c[2] - half_h + gap - cfg.shelf.board
            out[name] = Place(name, c, c[2] - half_h, c[0] - depth / 2, ceiling)
    return out


def add_setup(spec: mujoco.MjSpec, cfg, places: dict[str, Place], filled: bool) -> None:
    """Floor, table with scale, two shelf units, and place markers; all visual only."""
    wb = spec.worldbody
    wb.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.05], rgba=[0.82, 0.82, 0.8, 1], **INERT)
    wood, grey = [0.62, 0.45, 0.3, 1], [0.35, 0.35, 0.38, 1]
    sc = places["scale"]
    t = cfg.table
    top = sc.support_z - cfg.scale_height
    wb.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[sc.centre[0], sc.centre[1], top / 2],
                size=[t.half_x, t.half_y, top / 2], rgba=wood, **INERT)
    wb.add_geom(name="scale", type=mujoco.mjtGeom.mjGEOM_BOX,
                pos=[sc.centre[0], sc.centre[1], top + cfg.scale_height / 2],
                size=[0.06, 0.06, cfg.scale_height / 2], rgba=grey, **INERT)
    b = cfg.shelf.board
    for unit in sorted({n.split("-")[0] for n in places if n != "scale"}):
        mine = [p for n, p in places.items() if n.startswith(unit + "-")]
        ys = [p.centre[1] for p in mine]
        y0, y1 = min(ys) - cfg.shelf.margin, max(ys) + cfg.shelf.margin
        x = mine[0].centre[0]
        tops = sorted({round(p.support_z, 6) for p in mine})
        for i, z in enumerate(tops):
            wb.add_geom(name=f"shelf_{unit}_board{i}", type=mujoco.mjtGeom.mjGEOM_BOX,
                        pos=[x, (y0 + y1) / 2, z - b / 2], size=[cfg.shelf.depth / 2, (y1 - y0) / 2, b / 2],
                        rgba=wood, **INERT)
        # an open rack (boards, a back panel, four thin posts) so cameras see the hand inside it
        roof = tops[-1] + (tops[-1] - tops[0] if len(tops) > 1 else cfg.glass.height * 1.5)
        wb.add_geom(name=f"shelf_{unit}_back", type=mujoco.mjtGeom.mjGEOM_BOX,
                    pos=[x + cfg.shelf.depth / 2, (y0 + y1) / 2, roof / 2], size=[b / 2, (y1 - y0) / 2, roof / 2],
                    rgba=wood, **INERT)
        for side, y in (("l", y1), ("r", y0)):
            wb.add_geom(name=f"shelf_{unit}_post_{side}", type=mujoco.mjtGeom.mjGEOM_BOX,
                        pos=[x - cfg.shelf.depth / 2 + b / 2, y, roof / 2], size=[b / 2, b / 2, roof / 2],
                        rgba=wood, **INERT)
    for name, p in places.items():
        wb.add_site(name=f"place_{name}", pos=p.centre, size=[0.006, 0, 0], rgba=[0.1, 0.6, 0.2, 0.6])


def add_glass(body: mujoco.MjsBody, cfg, filled: bool) -> None:
    """A transparent glass held in the hand (site `glass` at its centre), full of water if `filled`."""
    g = cfg.glass
    pos, quat = list(g.offset), list(g.quat)
    glass = body.add_body(name="glass", pos=pos, quat=quat)
    glass.add_site(name="glass", size=[0.004, 0, 0], rgba=[1, 0, 0, 1])
    glass.add_geom(name="glass_wall", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[g.radius, g.height / 2, 0],
                   rgba=[0.8, 0.9, 1.0, 0.45], **INERT)
    if filled:
        glass.add_geom(name="water", type=mujoco.mjtGeom.mjGEOM_CYLINDER, pos=[0, 0, -0.003],
                       size=[g.radius * 0.9, g.height / 2 - 0.004, 0], rgba=[0.15, 0.45, 0.95, 0.7], **INERT)
