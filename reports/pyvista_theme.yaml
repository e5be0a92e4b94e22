# Look of the particle renders (sph.study.render); the config's `renders` table sets sizes.
background: white
cmap: viridis            # speed colour map (same as the report's figures)
fluid_opacity: 1.0
solid_color: [0.55, 0.55, 0.58]
solid_opacity: 1.0
solid_point_size: 2.0    # when a solids file holds points, not surfaces
lighting: true
show_walls: false       # tank/channel walls (box_walls bodies) hide the fluid; objects are drawn
