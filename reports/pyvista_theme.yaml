# Look of the particle renders (sph.study.render); the config's `renders` table sets sizes.
background: white
cmap: viridis            # speed colour map (same as the report's figures)
vorticity_cmap: YlOrRd   # |∇×v| in the surface figures: the calm bulk pale, vortical flow red
surface_color: [0.35, 0.6, 0.85]   # the fluid surface of the surface figures
surface_opacity: 0.6     # see-through, so that the hemisphere and the blocks show
surface_specular: 0.4
surface_solid_color: [0.45, 0.45, 0.5]   # the solids there: grey, apart from the red of YlOrRd
fluid_opacity: 0.55      # see-through, so that the hemisphere and the blocks show inside it
solid_color: [0.75, 0.2, 0.1]
solid_opacity: 1.0
solid_point_size: 5.0    # when a solids file holds points, not surfaces
lighting: true
show_walls: false       # tank/channel walls (box_walls bodies) hide the fluid; objects are drawn
outline_color: [0.2, 0.2, 0.2]   # the walls' bounding box, drawn as edges
outline_width: 1.5
