# Hybrid navigation (SPEC §5, dissertation ch. 6): the three stages of a leg to the mission's
# goal landmark — initialise, dead-reckoning navigation with ANS (adaptive_nav.yaml, as a
# subtree), vision-based final approach (self-calibration, the docking manoeuvre, visual servo).
#
#   sparta run trees/hybrid_mission.yaml --world worlds/workspace_1.yaml --json
#
# Rule 3, "goal close → vision", is the `goal_close` check below: the ANS stage runs until the
# pose estimate is within `vision_within_m` of the docking pose, and the camera takes over.
description: Dead reckoning with ANS to the goal's target zone, then calibration at the landmark and visual-servo docking.
include: [adaptive_nav.yaml]
main: hybrid
blackboard:
  vision_within_m: 1.2       # rule 3: this close to the docking pose (by the estimate), use vision
  calibrations: 0
  on_axis_deg: 0.3           # on the landmark's axis: the aspect within this (0.3° at 1.4 m is 7 mm)
  cycle_budget_s: 0.6        # a cycle that grabs a frame (0.2 s) and senses all round (0.26 s) is not an overrun
trees:
  hybrid:
    sequence:
      # Stage 1, initialise: find the goal landmark and take the pose it gives, if it is in
      # view from the start (it need not be: dead reckoning then starts from the start pose).
      - name: initialise
        force_success: { action: calibrate, with: { scan_deg: 90 } }
      # Stage 2, dead reckoning with ANS until the goal is close (rule 3).
      - name: dead_reckoning
        reactive_fallback:
          - name: goal_close
            check: "goal_distance_m <= vision_within_m"
          - subtree: main
      # Stage 3, vision: calibrate at the landmark (scanning wider, then backing off, when it is
      # not where the estimate says), get onto its axis, calibrate again there, servo to dock.
      - name: final_approach
        sequence:
          - action: stop
          - name: find_landmark
            fallback:
              - action: calibrate
              - action: calibrate
                with: { scan_deg: 150 }
              - sequence:
                  - action: drive_distance
                    with: { distance_m: -0.5, speed_mps: 0.2 }
                  - action: calibrate
                    with: { scan_deg: 180 }
          # Dead reckoning errs on the manoeuvre too (15 % of a metre is 15 cm): calibrate
          # again on the axis, and repeat the manoeuvre until the aspect says the robot is on it.
          - name: onto_the_axis
            retry: 5
            do:
              sequence:
                - action: align_on_axis
                - action: calibrate
                - check: "math::abs(landmark_aspect_deg) <= on_axis_deg"
          - name: dock
            action: servo
          # Fine heading and position at the dock: the aspect from the secondary disk's parallax,
          # and a last manoeuvre onto the axis where the servo stopped.
          - name: square_up
            sequence:
              - action: calibrate
              - action: align_on_axis
                with: { min_axis_m: 0.0 }
