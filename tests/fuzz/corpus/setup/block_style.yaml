world:
  gravity: [0, 0, -9.81]
arms:
  A:
    urdf: lwr4_gripper.urdf
    base_link: lwr_base
    tip_link: gripper_tcp
    base_in_world: {position: [0, 0.11, 1], rpy: [0.7, 0.8, 2.4]}
  B:
    urdf: lwr4_sponge.urdf
    base_link: lwr_base
    tip_link: sponge_tcp
    base_in_world:
      position: [0, -0.11, 1.0]
      rpy: [-0.7, 0.8, -2.4]
