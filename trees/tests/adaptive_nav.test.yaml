# Tree tests for trees/adaptive_nav.yaml, with the sensing, mapping and driving leaves
# substituted. The tree is one reactive sequence, re-run from the top every tick: the two guards
# (bumper, cycle budget), then sense → localize → integrate → assess → choose_sensing → rules →
# drive. A tree test has no robot, so the tick loop does not publish `cycle_s`: every test sets
# it (0.256 s, the full ring's cycle) unless it is what the test is about. Leaf paths:
#   main/no_contact/abort, main/cycle_within_budget/abort, main/drive (navigate), and the speed
#   rules main/rules/then (level 0), main/rules/else/then (level 1), main/rules/else/else (2).
# Tree tests cannot see notes, so an abort's reason is checked as which abort leaf ran (the
# reason becoming the note is tested for `abort` itself in behaviors/tests/ans_leaves.rs).
tree: ../adaptive_nav.yaml
tests:
  - name: reaches_the_goal_when_navigate_succeeds
    blackboard: { cycle_s: 0.256 }
    substitute:
      bumper_pressed: { returns: failure }
      sense: { returns: success }
      localize: { returns: success }
      fuse: { returns: success }
      assess: { returns: success, writes: { wodf: 0.0, v_max_mps: 0.6 } }
      select_level: { returns: success, writes: { level: 0, sonar_mask: 131, ir_mask: 0 } }
      navigate: { returns: running, ticks: 5, then: success }
    expect:
      status: success
      # navigate runs at ticks 1–5 and succeeds at tick 6; every tick re-runs the whole sequence.
      ticks: 6
      ticked:
        bumper_pressed: 6
        sense: 6
        localize: 6
        integrate: 6
        assess: 6
        choose_sensing: 6
        drive: 6
        "main/no_contact/abort": 0
        "main/cycle_within_budget/abort": 0
      halted: { drive: 0 }

  - name: bumper_contact_aborts_and_halts_the_running_drive
    blackboard: { cycle_s: 0.256 }
    substitute:
      bumper_pressed: { returns: failure, ticks: 3, then: success }
      sense: { returns: success }
      localize: { returns: success }
      fuse: { returns: success }
      assess: { returns: success }
      select_level: { returns: success, writes: { level: 1, sonar_mask: 199, ir_mask: 131 } }
      navigate: { returns: running }
    expect:
      status: failure
      # Contact at tick 4: the guard's abort ("bumper contact: stopped") fails the sequence
      # before sense, and the drive that ran at ticks 1–3 is halted once.
      ticks: 4
      ticked: { "main/no_contact/abort": 1, "main/cycle_within_budget/abort": 0, sense: 3, drive: 3 }
      halted: { drive: 1 }

  - name: an_overrun_cycle_aborts_before_anything_senses_or_moves
    blackboard: { cycle_s: 0.31 }
    substitute:
      bumper_pressed: { returns: failure }
      sense: { returns: success }
      localize: { returns: success }
      fuse: { returns: success }
      assess: { returns: success }
      select_level: { returns: success }
      navigate: { returns: running }
    expect:
      status: failure
      ticks: 1
      ticked: { "main/cycle_within_budget/abort": 1, "main/no_contact/abort": 0, sense: 0, drive: 0 }

  - name: a_cycle_exactly_at_the_budget_is_within_it
    blackboard: { cycle_s: 0.3 }
    substitute:
      bumper_pressed: { returns: failure }
      sense: { returns: success }
      localize: { returns: success }
      fuse: { returns: success }
      assess: { returns: success }
      select_level: { returns: success, writes: { level: 2, sonar_mask: 255, ir_mask: 255 } }
      navigate: { returns: success }
    expect:
      status: success
      ticks: 1
      ticked: { "main/cycle_within_budget/abort": 0, drive: 1 }

  - name: a_tighter_budget_turns_the_same_cycle_into_an_overrun
    blackboard: { cycle_s: 0.256, cycle_budget_s: 0.2 }
    substitute:
      bumper_pressed: { returns: failure }
      navigate: { returns: success }
    expect:
      status: failure
      ticks: 1
      ticked: { "main/cycle_within_budget/abort": 1, sense: 0 }

  - name: before_any_cycle_has_run_the_budget_guard_passes
    # The tree starts `cycle_s` at 0, so a tick loop that does not publish it (no robot
    # attached) does not trip the overrun guard.
    substitute:
      bumper_pressed: { returns: failure }
      sense: { returns: success }
      localize: { returns: success }
      fuse: { returns: success }
      assess: { returns: success, writes: { wodf: 0.01 } }
      select_level: { returns: success, writes: { level: 0, sonar_mask: 131, ir_mask: 0 } }
      navigate: { returns: success }
    expect:
      status: success
      ticks: 1
      ticked: { "main/cycle_within_budget/abort": 0, sense: 1 }

  - name: level_0_drives_at_the_clear_speed
    blackboard: { cycle_s: 0.09, speed_cap_mps: 0.0 }
    substitute:
      bumper_pressed: { returns: failure }
      sense: { returns: success }
      localize: { returns: success }
      fuse: { returns: success }
      assess: { returns: success, writes: { wodf: 0.01 } }
      select_level: { returns: success, writes: { level: 0, sonar_mask: 131, ir_mask: 0 } }
      navigate: { returns: running, ticks: 2, then: success }
    expect:
      status: success
      ticks: 3
      blackboard: { speed_cap_mps: 0.85, level: 0, sonar_mask: 131, ir_mask: 0 }
      ticked: { "main/rules/then": 3, "main/rules/else/*": 0 }

  - name: level_1_drives_at_the_busy_speed
    blackboard: { cycle_s: 0.1556, speed_cap_mps: 0.0 }
    substitute:
      bumper_pressed: { returns: failure }
      sense: { returns: success }
      localize: { returns: success }
      fuse: { returns: success }
      assess: { returns: success, writes: { wodf: 0.08 } }
      select_level: { returns: success, writes: { level: 1, sonar_mask: 199, ir_mask: 131 } }
      navigate: { returns: success }
    expect:
      status: success
      ticks: 1
      blackboard: { speed_cap_mps: 0.85 }
      ticked: { "main/rules/then": 0, "main/rules/else/then": 1, "main/rules/else/else": 0 }

  - name: level_2_drives_at_the_cluttered_speed
    blackboard: { cycle_s: 0.2556, speed_cap_mps: 0.0 }
    substitute:
      bumper_pressed: { returns: failure }
      sense: { returns: success }
      localize: { returns: success }
      fuse: { returns: success }
      assess: { returns: success, writes: { wodf: 0.3 } }
      select_level: { returns: success, writes: { level: 2, sonar_mask: 255, ir_mask: 255 } }
      navigate: { returns: running, ticks: 1, then: success }
    expect:
      status: success
      ticks: 2
      blackboard: { speed_cap_mps: 0.7, level: 2 }
      ticked: { "main/rules/then": 0, "main/rules/else/then": 0, "main/rules/else/else": 2 }

  - name: the_speed_caps_are_read_from_the_blackboard
    blackboard:
      cycle_s: 0.2556
      speed_cap_mps: 0.0
      clear_speed_mps: 0.8
      busy_speed_mps: 0.6
      cluttered_speed_mps: 0.45
    substitute:
      bumper_pressed: { returns: failure }
      sense: { returns: success }
      localize: { returns: success }
      fuse: { returns: success }
      assess: { returns: success }
      select_level: { returns: success, writes: { level: 2 } }
      navigate: { returns: success }
    expect:
      status: success
      blackboard: { speed_cap_mps: 0.45 }

  - name: a_failing_sensing_step_fails_the_mission_before_the_drive
    blackboard: { cycle_s: 0.256 }
    substitute:
      bumper_pressed: { returns: failure }
      sense: { returns: success, ticks: 2, then: failure }
      localize: { returns: success }
      fuse: { returns: success }
      assess: { returns: success }
      select_level: { returns: success }
      navigate: { returns: running }
    expect:
      status: failure
      ticks: 3
      ticked: { drive: 2, localize: 2 }
      halted: { drive: 1 }
