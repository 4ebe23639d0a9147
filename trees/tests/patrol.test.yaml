# Tree tests for trees/patrol.yaml. Tick counts are hand-computed at dt = 0.1 s:
# - a visit takes 6 ticks: `wait 0.5` starts (tick 1), finishes 5 ticks later, and the loop's
#   yield ends the iteration at the tick after; 7 visits (energy 10 → 3) end at tick 42;
# - at tick 43 the loop condition is false and docking starts in the same tick; `wait 1.0`
#   finishes 10 ticks later, at tick 53, where the latch succeeds.
tree: ../patrol.yaml
tests:
  - name: completes_the_patrol_and_docks
    expect:
      status: success
      ticks: 53
      blackboard: { visited: 7, energy: 3, docked: true }
      ticked: { latch: 1 }

  - name: low_energy_goes_straight_home
    blackboard: { energy: 3 }
    expect:
      status: success
      ticks: 11
      blackboard: { visited: 0, docked: true }

  - name: a_failing_latch_is_retried_three_times
    substitute:
      latch: { returns: failure }
    expect:
      status: failure
      ticks: 73            # attempts end at ticks 53, 63, 73
      ticked: { latch: 3 }
      blackboard: { docked: false }

  - name: a_hanging_approach_times_out_and_is_halted_once
    substitute:
      approach: { returns: running }
    expect:
      status: failure
      ticks: 143           # the 10 s deadline starts at tick 43
      ticked: { approach: 101 }
      halted: { approach: 1, "patrol/go_home/**": 1 }

  - name: visits_are_counted_through_the_subtree_parameter
    blackboard: { energy: 5 }
    substitute:
      "patrol/rounds/visit/wait": { returns: success }
    expect:
      status: success
      blackboard: { visited: 2 }
