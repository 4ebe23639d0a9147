# A patrol on core leaves only: visit places while energy lasts, then dock, with a timeout and
# retries on the dock. Robot leaves (sense, fuse, navigate, calibrate) replace the waits once the
# simulator lands; the shape of the mission stays.
description: Patrol while energy lasts, then dock.
include: [lib/common.yaml]
blackboard:
  energy: 10            # units; one per visit
  reserve: 3            # keep this much for the way home
  visited: 0
  docked: false
main: patrol
trees:
  patrol:
    sequence:
      - name: rounds
        while: "energy > reserve"
        do:
          - subtree: visit
            with: { counter: "{visited}", seconds: 0.5 }
          - action: increment
            with: { key: energy, by: -1 }
      - name: go_home
        timeout: 10.0
        do:
          retry: 3
          do:
            subtree: dock
            with: { energy: "{energy}" }
      - action: log
        with: { message: "patrol complete" }
