# The scripted driver's plan in the building (launch/sim.launch scene:=building loads it over config/scripted_joy.yaml's
# legs): looped legs of mbcbf.sim.scripted_pad with waypoints; the map is config/maps/building.yaml.
legs:
  # down the corridor's middle, through the door's middle, past the person into the room
  - {intention: go-to-goal, waypoints: [[9.0, 0.0], [10.8, 0.0], [12.6, 0.0]], goal: [14.9, -0.3], duration: 30.0}
  # turn round where the room is open (the footprint's 1.19 m turning circle clears everything by >= 0.4 m there)
  # and drive back west between the south chairs and the person toward the door.  No waypoint round the table's
  # east end: the 0.89 x 0.52 m robot cannot pass north of the table (0.39 m between the north chairs' margin and
  # the wall's), and the pure-pursuit driver, leaving a waypoint at (15.1, 0.6) 0.5 m early (capture), began its
  # 100 deg left turn beside the south chair and ended at (14.76, 0.72), where 54 of 360 headings -- those toward
  # the door -- are 1 cm inside the chair's margin: the turn in place was refused for the rest of the run
  # (docs/buildings.md, session 10)
  - {intention: go-to-goal, goal: [12.0, 0.1], duration: 10.0}
  # out through the door and back up the corridor
  - {intention: go-to-goal, waypoints: [[10.8, 0.0], [9.0, 0.0]], goal: [2.0, 0.0], duration: 20.0}
