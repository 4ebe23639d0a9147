# Drive a square by dead reckoning, stopping at once if a bumper is pressed.
# `sparta run trees/square.yaml --world worlds/workspace_1.yaml`
description: Drive a square by dead reckoning; stop on contact.
blackboard:
  side_m: 0.8
  speed_mps: 0.4
trees:
  main:
    reactive_sequence:
      - name: no_contact            # re-checked every SID cycle
        invert: { condition: bumper_pressed }
      - name: square
        repeat: 4
        do:
          - name: side
            action: drive_distance
            with: { distance_m: "{side_m}", speed_mps: "{speed_mps}" }
          - name: corner
            action: turn_by
            with: { angle_deg: 90 }
