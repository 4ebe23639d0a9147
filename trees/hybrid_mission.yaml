# Hybrid navigation (SPEC §5, dissertation ch. 6): the three stages of each leg of the mission —
# initialise (face the leg's landmark), dead-reckoning navigation with ANS (adaptive_nav.yaml, as
# a subtree), vision-based final approach. A leg to a `via` landmark ends with a
# self-calibration there; the last leg, to the goal landmark, with the docking manoeuvre and the
# visual servo.
#
#   sparta run trees/hybrid_mission.yaml --world worlds/workspace_1.yaml --json
#
# Rule 3, "goal close → vision", is the `goal_close` check below: the ANS stage runs until the
# pose estimate is within the leg's target zone (`leg_zone_m`: the 95 % circle of the estimate's
# uncertainty round `leg_pose`, no larger than the room the landmark can be calibrated from), and
# the camera takes over.
description: Dead reckoning with ANS to the goal's target zone, then calibration at the landmark and visual-servo docking.
include: [adaptive_nav.yaml]
main: hybrid
blackboard:
  calibrations: 0
  on_axis_deg: 4.0           # near the landmark's axis: the aspect within this (4° at 1.4 m is 10 cm; the servo closes the rest)
  facing_deg: 0.2            # squared up: the calibrated heading within this of the docking pose's
  cycle_budget_s: 0.6        # a cycle that grabs a frame (0.2 s) and senses all round (0.26 s) is not an overrun
trees:
  hybrid:
    sequence:
      # Stage 1, initialise: find the first leg's landmark and take the pose it gives, if it is
      # in view from the start (it need not be: dead reckoning then starts from the start pose).
      - name: initialise
        force_success: { action: calibrate, with: { scan_deg: 90 } }
      # Legs to `via` landmarks: there and calibrate, without docking.
      - name: via_legs
        while: "!last_leg"
        do:
          - subtree: to_the_landmark
          - action: next_leg
      - subtree: to_the_landmark
      # Stage 3 of the last leg: get near the goal landmark's axis, calibrate again there, and
      # servo to dock, closing onto the axis on the way.
      - name: final_approach
        # As `find_landmark` below: sense all round every cycle and give way to walkers — and
        # keep dead reckoning on the prior map's walls while the manoeuvre moves the robot.
        reactive_sequence:
          - action: sense
          - action: localize
          - action: fuse
          - action: give_way
          - name: dock_at_the_landmark
            sequence:
              # Dead reckoning errs on the manoeuvre too (a sideways step of a few centimetres errs
              # by as much): calibrate again, and repeat until the aspect says the robot is near the
              # axis; the servo steers onto it from there, on the camera.
              - name: onto_the_axis
                retry: 5
                do:
                  sequence:
                    - action: align_on_axis      # to the axis 1.4 m out (at least): room for the servo
                    - action: calibrate
                    - check: "math::abs(landmark_aspect_deg) <= on_axis_deg"
              - name: dock
                action: servo
              # Fine heading at the dock, from the secondary disk's parallax: turn (on the spot, so
              # the position stays) until the calibrated heading faces along the axis.
              - name: square_up
                sequence:
                  - action: calibrate
                  - retry: 5
                    do:
                      fallback:
                        - check: "math::abs(facing_error_deg) <= facing_deg"
                        - sequence:
                            - action: face_axis
                            - action: calibrate
                            - check: "math::abs(facing_error_deg) <= facing_deg"
  # Stages 2 and 3 of a leg up to the calibration: dead reckoning with ANS until the estimate is
  # in the leg's target zone (rule 3), then calibration at it — scanning wider, then backing off,
  # when it is not where the estimate says.
  to_the_landmark:
    sequence:
      - name: dead_reckoning
        reactive_fallback:
          - name: goal_close
            check: "leg_distance_m <= leg_zone_m"
          - subtree: main
            with: { goal: "{leg_pose}" }
      - action: stop
      - name: find_landmark
        # Working in one place — calibrating, lining up, docking — the robot stands in the way of
        # anyone walking by (a docking axis may cross a walker's lane): it senses all round every
        # cycle (no dither: the camera rides on the turntable), and steps out of the way of a
        # walker who would come too near; the work halted meanwhile starts afresh once the way
        # is clear.
        reactive_sequence:
          - action: sense
          - action: fuse
          - action: give_way
          - fallback:
              - action: calibrate
              - action: calibrate
                with: { scan_deg: 150 }
              - sequence:
                  - action: drive_distance
                    with: { distance_m: -0.5, speed_mps: 0.2 }
                  - action: calibrate
                    with: { scan_deg: 180 }
