# The building scene of `make demo SCENE=building` (launch/sim.launch scene:=building), loaded at the root
# namespace after config/robot.yaml and config/perception.yaml: each top-level key is a node's name.
# The building itself (corridor, 0.9 m door, room with a table and chairs) is config/maps/building.yaml.

safety_filter:
  static_obstacles: []        # no traffic cone: every obstacle comes from static_obstacles (yaml) or the tracker (sensed)

static_obstacles:             # nodes/static_obstacles (obstacles:=yaml)
  obstacles_from: ""          # not the cone of robot.yaml
  obstacles:                  # two people standing in the room; radius = 0.25 m person + 0.45 m margin [m]
    - {x: 12.6, y: -1.0, radius: 0.7}
    - {x: 11.4, y: 2.1, radius: 0.7}
  # map: set by launch/sim.launch (arg map); walls_as_discs: set by the launch arg walls_as_discs

sim_sensors:                  # nodes/sim_sensors (obstacles:=sensed): the same people as cylinders, the map as panels
  scene:
    - {x: 12.6, y: -1.0, radius: 0.25, height: 1.7}
    - {x: 11.4, y: 2.1, radius: 0.25, height: 1.7}
