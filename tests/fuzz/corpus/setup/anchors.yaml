arms:
  A: &arm {urdf: lwr4.urdf, base_link: lwr_base, tip_link: lwr_link_7, base_in_world: {position: [0, 0, 0], rpy: [0, 0, 0]}}
  B: *arm
