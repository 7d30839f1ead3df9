"""Robot replay: the iCub in MuJoCo carries a glass with a velocity profile (scene -> path -> IK -> checks)."""

import os

# MuJoCo picks its OpenGL platform at import: render headless unless the user chose otherwise.
os.environ.setdefault("MUJOCO_GL", "egl")
