"""Procedural apartments: the project's embedded default data set (metres, no download).

Every plan is a tiling of axis-aligned rectangular rooms laid out by a few zoning
rules that real (mostly Japanese) apartments follow, so that a GAN can learn room
arrangements from them. A plan is built in a canonical frame (entrance in the front
wall, living zone at the back) on a 1 cm integer lattice, so that shared walls match
exactly; the finished plan is turned by a random one of the eight rotations and
reflections of the square and shifted so that its bounding box starts at ``(0, 0)``.
Coordinates are wall centre lines; ``wall_thickness`` is passed on to the rasteriser
and keeps doors clear of wall corners.

Room program
    The room count ``n`` is drawn uniformly from ``[min_rooms, max_rooms]`` and the
    plan has exactly ``n`` rooms (entrance, corridor and balcony count as rooms).
    Every plan has one ``entrance`` and at least one ``living_room`` or ``bedroom``.

    * *Studio* (1R/1K/1DK; every ``n <= 7`` and half of ``n = 8``): entrance and one
      main room (a bedroom, or a living room in 40 % of plans; a bedroom when
      ``n = 8``), a bathroom when ``n >= 3``, a kitchen when ``n >= 4``, and ``n - 4``
      of {balcony, toilet, washroom, closet (only with a bedroom)}.
    * *Corridor* (1LDK-4LDK; every ``n >= 9`` and half of ``n = 8``): entrance,
      corridor, living room, kitchen, bathroom, washroom, toilet and a bedroom, then
      ``n - 8`` more drawn one at a time from {balcony (weight 3, at most one),
      bedroom (1.6, at most 4), closet (1.3, at most one per bedroom)}.

Zoning (canonical frame; lengths in metres)
    * Corridor plans: a spine of entrance (1.2-1.7 deep) and corridor (1.1-1.5 wide)
      runs from the front wall to the living zone. On one or both sides of it lie
      stacks 2.7-3.6 deep, cut across into units that each meet the spine: a bedroom
      (2.6-4.5 along the spine) with an optional closet strip (0.7-0.95) between it
      and the next unit; the wet cluster, at most 2.9 along the spine (next to the
      spine an inner column 1.3-1.9 wide of toilet (0.98-1.15 x column width) and
      washroom (1.5-1.9), the bathroom (1.3-2.0 wide, at most 5 m^2) behind both);
      and possibly the kitchen (2.0-3.6) as the stack's last unit, facing the
      living room. The living zone (3.3-4.3 deep) spans the back: the living room
      (3.3-8.0 wide), then the kitchen (2.2-3.0 wide) if it is not in a stack, and
      possibly a bedroom (2.6-3.6 wide, its closet strip in front) on the living
      room's other side. Where the kitchen goes and whether the zone has a bedroom
      are drawn among the choices that keep the living room within its widths and
      give two-sided plans 2 or at least 4 stack units, or 3 where one bedroom with
      a closet faces the wet cluster (the kitchen then ends the wet cluster's stack:
      the short wet cluster alone cannot match the bedroom and its closet); units
      are then split between the stacks (most balanced splits) and stretched within
      their ranges so both stacks end flush, the bedrooms, closets and kitchen
      taking the slack. One-sided plans (corridor along an outer wall) occur only
      with one bedroom.
    * Studio plans: a front band of a service column (1.6-2.1 wide, at most 1.9
      with a toilet: toilet, washroom and bathroom slices in a row, the washroom
      next to the bathroom, an optional closet slice at the back), a hall column
      (1.2-1.6 wide: the entrance, then a hall kitchen) and optionally a
      side-kitchen column (1.6-2.0 wide); or instead a dining-kitchen band (2.0-2.7
      deep) across the width behind the front band; then the main room band
      (3.0-4.2 deep) with an optional closet column (0.75-0.95). The band is as
      deep as the service column's rooms want (the bathroom 1.6-2.0, the washroom
      1.5-1.9, each slice within its room's size cap); the entrance and the hall or
      side kitchen take up the difference. An entrance alone in the hall column
      is at most 2.8 deep, so a longer service column gets a hall kitchen beside it;
      the entrance | hall kitchen boundary is put where every service room keeps a
      door to one of them.
    * A balcony (1.0-1.6 deep) runs along the whole back edge of the living zone or
      main band, outside it; the outline includes it.

Outlines (drawn by ``outline_weights``; ``outline_kind`` classifies an outline)
    * rect: all zones flush.
    * L: one stack starts 1.5-3.0 behind the front wall, the living zone reaches
      1.2-3.0 past one side, or it stops short of one stack (back corner notch);
      studios: the main band is 0.9-2.0 wider on one side.
    * T: the living zone reaches 1.2-2.2 past both sides, or is narrower than the
      stacks by at least 1.2 on both sides; studios: the main band is wider on both
      sides.
    * U: a recessed entrance (0.8-1.4 deep notch in the front wall between the two
      stacks, each starting with a bedroom, so only with two or more stack
      bedrooms; or between a studio's service and side-kitchen columns, deep enough
      for the entrance to reach the end of the service column), or a 1.2-2.4 gap
      between two units of a stack (a side notch that bares the corridor wall).
      Where one bedroom faces the wet cluster, an L or U gap goes beside the wet
      cluster, at most as long as the bedroom can outgrow it (or, with the kitchen
      behind the wet cluster, beside the bedroom).
    * A kind the program cannot realise (U for studios without a kitchen) or whose
      geometry fails ten times is replaced by another (by weight) or by rect.

Room sizes
    Wet rooms, entrance and closets stay near real sizes (a unit bath is about
    1.6 x 2.0, a toilet 0.8-1.0 x 1.2-1.8, a washroom 1.6-2.0 square, a genkan
    1-4 m^2) in every layout: bathroom at most 5 m^2 and 2.9 long, toilet 2.5 m^2
    and 1.9 long, washroom 4.5 m^2, entrance 4 m^2, closet 3.6 m^2. The zoning
    rules keep to these caps; a layout that would break one is drawn again.

Doors (a spanning tree rooted outside: ``n`` doors, every room reachable)
    * The entrance has the one door in the outer wall, in its front edge.
    * Corridor plans: entrance-corridor (an opening in 60 % of plans); each stack
      bedroom, washroom and toilet off the corridor, or off the entrance where that
      is the part of the spine it meets; bathroom off the washroom; closet off its
      bedroom; corridor end to the living room or kitchen (whichever it meets, the
      living room in 70 % when both); living room-kitchen (an opening in 70 %);
      zone bedroom off the living room (off the corridor when it meets it);
      balcony off the living room (or in 30 % off a zone bedroom).
    * Studios: entrance-kitchen (hall, side or dining kitchen; an opening in 50 %);
      toilet and washroom off the hall column, bathroom off the washroom (or the
      hall column); main room off the hall/dining kitchen, else off the entrance;
      closet and balcony off the main room.
    * A door is a segment of ``door_width`` on the wall shared by exactly the two
      rooms it joins (the outer wall for the entrance), at least
      ``max(5 cm, wall_thickness / 2 + 2 cm)`` from both ends of that shared wall;
      an opening (open plan) is a wider segment, up to the whole clear wall.

Output
    Rooms are rectangles (``Room.polygon``, four vertices) that tile the outline
    without overlaps or gaps. ``walls`` holds every room boundary once as maximal
    collinear runs (outer boundary included); ``outline`` is the boundary of the
    rooms' union (balcony included), counter-clockwise with ``x`` right and ``y``
    up; ``outline_is_wall`` is ``False`` and ``metres_per_unit`` 1. With the default
    config plans cover 13-130 m^2 (median 41; studios 13-49, corridor plans 40-130)
    and span at most 17 m.

Plan ``i`` of a split is drawn from
``np.random.default_rng(np.random.SeedSequence([seed, SPLIT_CODES[split], i]))``, so
plans do not depend on how many are generated or on each other. Any change to this
package changes the data set (the ``plans`` stage depends on its files).

Modules
    ``config`` (roles, outline kinds, size caps, :func:`resolve_generator_config`),
    ``layout`` (random draws, the cm-lattice :class:`Layout`, outline of the rooms' union),
    ``corridor`` and ``studio`` (the zoning rules of the two families), ``doors`` (door
    segments, :func:`room_graph`), ``generator`` (room program, outline kind, the entry
    points :func:`generate_plan`, :func:`generate_split`, :func:`outline_kind`).
"""
