# The Adaptive Navigation Strategy (SPEC §3, rules 1 and 2 of §5): drive from the start to the
# mission's docking pose by dead reckoning, avoiding obstacles on line, sensing little and going
# fast where the way ahead is clear, sensing more and going slower where it is cluttered.
#
#   sparta run trees/adaptive_nav.yaml --world worlds/cluttered_hall.yaml --json
#   sparta experiment ans --world worlds/cluttered_hall.yaml --seeds 20
#
# One tick of this tree is one Sensing-Integration-Decision cycle; the sensors a cycle fires set
# its length μ (eq. 4.2), and μ bounds the safe speed (Prop. 4.1 / the braking-aware law).
description: Dead-reckoning navigation to the docking pose with the Adaptive Navigation Strategy.
blackboard:
  fixed_level: -1            # -1: adapt (ANS); 0, 1, 2 pin a sensing level (the baselines)
  switching_rule: band       # Table 4.1 as G bands (`band`) or as printed, on ΔG (`delta`)
  level: 2                   # the first cycle looks all round
  at_least: 0                # a floor under the adaptive level (a sign of danger raises it)
  sonar_mask: 255
  ir_mask: 255
  busy_at: 0.08              # G from which the robot senses more (level 1) ...
  cluttered_at: 0.16         # ... and from which it senses all round (level 2)
  clear_speed_mps: 0.85      # rule 1: top speed (SPARTA's fastest, 850 mm/s)
  busy_speed_mps: 0.85       # some clutter: richer sensing, speed kept (a lower cap here cost speed, not contacts)
  cluttered_speed_mps: 0.7   # rule 2, cluttered: full ring and a lower speed
  danger_hold_s: 3.0         # the danger sign (below) holds this long after the last such echo: turning away, the sparse sensing would not hear them
  speed_cap_mps: 0.55
  cycle_budget_s: 0.3        # the full ring costs 0.256 s; longer means something overran
  cycle_s: 0.0               # provided by the tick loop each cycle (0 before the first)
trees:
  main:
    params: { goal: "{goal_pose}" }   # the pose to drive to (a mission leg's, when a tree calls this one)
    body:
      reactive_sequence:
        # Safety guard, re-checked at the start of every SID cycle, before anything moves.
        - name: no_contact
          fallback:
            - invert: { condition: bumper_pressed }
            - action: abort
              with: { reason: "bumper contact: stopped" }
        - name: cycle_within_budget
          fallback:
            - check: "cycle_s <= cycle_budget_s"
            - action: abort
              with: { reason: "SID cycle overran its budget: stopped" }
        # Sensing and Integration.
        - name: sense
          action: sense
          with: { sonar_mask: "{sonar_mask}", ir_mask: "{ir_mask}", dither_deg: 22.5 }  # half the sonars' spacing: every other scan hears in the gaps between the beams
        - name: localize            # keep dead reckoning on the prior map's walls (remove: pure dead reckoning)
          action: localize
        - name: integrate
          action: fuse
        # Decision: how cluttered is the way ahead (WODF, eq. 4.11), what may the speed be.
        - name: assess
          action: assess
          with: { sonar_mask: "{sonar_mask}", ir_mask: "{ir_mask}", law: braking, danger_hold_s: "{danger_hold_s}" }
        - name: danger_sign          # an echo nothing known explains, near: something moved in
          if: { check: "movers_near > 0" }
          then: { action: set, with: { key: at_least, value: 2 } }
          else: { action: set, with: { key: at_least, value: 0 } }
        - name: choose_sensing       # Table 4.1, by `switching_rule` (band: G bands with hysteresis)
          action: select_level
          with:
            rule: "{switching_rule}"
            busy_at: "{busy_at}"
            cluttered_at: "{cluttered_at}"
            hysteresis: 0.01
            fixed: "{fixed_level}"
            at_least: "{at_least}"
        - name: rules
          if: { check: "level == 0" }
          # Rule 1: no sign of danger (sparse sensing chosen, nothing unexplained near) → top speed (within the safe speed of the sparse sensing).
          then: { action: set, with: { key: speed_cap_mps, value: "{clear_speed_mps}" } }
          # Rule 2: clutter → a better map (the richer level chosen above) and a lower speed.
          else:
            if: { check: "level == 1" }
            then: { action: set, with: { key: speed_cap_mps, value: "{busy_speed_mps}" } }
            else: { action: set, with: { key: speed_cap_mps, value: "{cluttered_speed_mps}" } }
        - name: drive
          action: navigate
          with: { goal: "{goal}", speed_mps: "{v_max_mps}", max_speed_mps: "{speed_cap_mps}" }
