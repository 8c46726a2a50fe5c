arms: {A: {urdf: lwr4.urdf, base_link: lwr_base, tip_link: lwr_link_7, base_in_world: {position: [1e308, -.inf, .nan], rpy: [0x10, 1e-320, "0"]}}, B: [1, 2]}
