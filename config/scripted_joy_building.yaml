# The scripted driver's plan in the building (launch/sim.launch scene:=building loads it over config/scripted_joy.yaml's
# legs): looped legs of mbcbf.sim.scripted_pad with waypoints; the map is config/maps/building.yaml.
legs:
  # down the corridor's middle, through the door's middle, past the person into the room
  - {intention: go-to-goal, waypoints: [[9.0, 0.0], [10.8, 0.0], [12.6, 0.0]], goal: [14.9, -0.3], duration: 30.0}
  # round the table's east end (chairs on its north and south sides) and back past it toward the door
  - {intention: go-to-goal, waypoints: [[15.1, 0.6]], goal: [12.0, 0.1], duration: 10.0}
  # out through the door and back up the corridor
  - {intention: go-to-goal, waypoints: [[10.8, 0.0], [9.0, 0.0]], goal: [2.0, 0.0], duration: 20.0}
