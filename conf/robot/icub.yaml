# The replay robot and set-up (kinegen.robot). Lengths in m, angles in rad unless named _deg.
model: iCubGazeboV2_5          # from the icub-models package, loaded at run time
root_yaw_deg: 180              # iCub's root frame looks along -x; the world looks along +x
hand_body: r_hand_dh_frame     # the palm frame (z out of the palm, y along the thumb): the glass hangs off it
shoulder_body: r_shoulder_1    # anchors the set-up (see setup.reach_scale)
arm_joints: [r_shoulder_pitch, r_shoulder_roll, r_shoulder_yaw, r_elbow, r_wrist_prosup, r_wrist_pitch, r_wrist_yaw]
torso_joints: [torso_pitch, torso_roll, torso_yaw]
use_torso: true                # the torso helps reach the far shelf, as people lean
# Rest pose; the URDF's zero pose has both elbows outside their 15-106 deg range.
home: {r_elbow: 0.6, l_elbow: 0.35, r_shoulder_roll: 0.25, l_shoulder_roll: 0.2, r_shoulder_pitch: -0.3}
# iCub's URDF gives 50000 rad/s for arm and torso joints (a placeholder): above this we use the default.
max_plausible_velocity: 20.0
default_velocity: 3.0          # rad/s (about 170 deg/s)
control_rate: 100              # Hz of the exported joint trajectory

# What the scene shows for a class: the glass is full of water when the class's property levels
# match all of these (a property the scheme lacks never matches; {} = never filled).
glass:
  filled_when: {careful: true}

setup:
  reach_scale: 0.5             # robot / human distances (forward, up) about the right shoulder: iCub's arm is shorter
  lateral_scale: 0.3           # robot / human sideways: a person turns and steps to the far shelf, iCub stands
  human_shoulder: [-0.1, -0.18, 1.3]   # where the person's right shoulder was (m, surrogate set-up frame)
  # held against the palm, its axis along the thumb (-y of the palm frame) turned 30 deg about the fingers
  # and 15 deg about the palm normal: of the mounts tried, the one whose upright glass leaves the
  # wrist least often at its limits (iCub's wrist pitch stops at 25 deg, its yaw at -20/25 deg)
  glass: {radius: 0.028, height: 0.08, offset: [0.015, 0.0, 0.036], quat: [0.4957, 0.8586, 0.113, 0.0653]}
  shelf: {depth: 0.16, board: 0.012, margin: 0.05}
  table: {half_x: 0.07, half_y: 0.07}
  scale_height: 0.025

path:
  margin: 0.01                 # m the glass backs out beyond the shelf's front edge before turning
  lift: 0.015                  # m the glass rises off a board while backing out (and lowers going in)
  scale_lift: 0.03             # m straight up off the scale (straight down onto it)
  handle: 0.05                 # m, Bezier handle length: how wide the turn between the straight pieces is
  samples: 2000                # points of the dense path used for its arc length

ik:
  solver: daqp
  substeps: 3                  # QP solves per control step (each within the velocity limits)
  damping: 1.0e-4
  position_cost: 1.0
  orientation_cost: 0.05       # keep the glass upright (a soft wish; position wins)
  posture_cost: 1.0e-3         # pulls every moved joint towards the rest pose
  torso_posture_cost: 0.005    # ... the torso more: lean only when the arm alone cannot reach
  tolerance: 0.001             # m: a static target counts as reached below this
  max_iterations: 400
  limit_margin: 1.0e-3         # rad: within this of a joint limit counts as a limit hit

# python run.py stage=replay class=W2-C: one synthetic and one real profile of the class, side by side
replay:
  start: A-lower-left          # a place: {A,B}-{lower,upper}-{left,right} or scale
  goal: scale
  index: 0                     # which profile of the synthetic (and of the real) set

render:                        # headless MP4 + keyframe strip (MUJOCO_GL=egl)
  enabled: true
  width: 480
  height: 360
  fps: 20
  shadows: true                # false: about half the time per frame in software OpenGL (the smoke profile)
  reflections: true
  keyframes: 6
  lookat: [0.18, -0.05, 0.62]  # front right of the robot: shelves, scale and glass in view
  distance: 1.2
  azimuth: 250
  elevation: -30
  control_rate: ${..control_rate}

rerun:
  mode: save                   # save (an .rrd next to the replay) | spawn (start a viewer) | connect
  url: null                    # for connect, e.g. rerun+http://127.0.0.1:9876/proxy
  every: 4                     # log body poses every n control steps (speed plots at every step)
  offset: [0.0, 0.9, 0.0]      # where the second robot (real profile) stands, m

# python run.py stage=legibility: does the robot's motion read as what it carries?
legibility:
  per_class: 20                # synthetic profiles replayed per class, each between a random shelf place and the scale
  seed: 0
