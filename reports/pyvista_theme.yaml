# Look of the particle renders (sph.study.render); the config's `renders` table sets sizes.
background: white
cmap: viridis            # speed colour map (same as the report's figures)
fluid_opacity: 0.55      # see-through, so that the hemisphere and the blocks show inside it
solid_color: [0.75, 0.2, 0.1]
solid_opacity: 1.0
solid_point_size: 5.0    # when a solids file holds points, not surfaces
lighting: true
show_walls: false       # tank/channel walls (box_walls bodies) hide the fluid; objects are drawn
outline_color: [0.2, 0.2, 0.2]   # the walls' bounding box, drawn as edges
outline_width: 1.5
