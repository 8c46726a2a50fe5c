# Two different arms on the torso of dual_lwr4.yaml: a KUKA LWR 4+ with gripper as arm A
# (reference arm, 7 joints, left) and a Universal Robots UR5 as arm B (tool arm, 6 joints,
# right; models/ur5.urdf, from models/generate_ur5.py). Same frames and rpy convention as
# dual_lwr4.yaml; B's base sits 0.15 m right of the torso centre, inclined like the LWR's.
world: {gravity: [0, 0, -9.81]}
arms:
  A: {urdf: lwr4_gripper.urdf, base_link: lwr_base, tip_link: gripper_tcp, base_in_world: {position: [0.0, 0.11, 1.0], rpy: [0.7137243789447654, 0.8480620789814806, 2.4278682746450273]}}
  B: {urdf: ur5.urdf, base_link: ur5_base, tip_link: ur5_tool0, base_in_world: {position: [0.0, -0.15, 1.0], rpy: [-0.7137243789447654, 0.8480620789814806, -2.4278682746450273]}}
