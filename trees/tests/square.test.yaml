# Tree tests for trees/square.yaml, with the motion leaves substituted.
tree: ../square.yaml
tests:
  - name: four_sides_and_four_corners
    substitute:
      bumper_pressed: { returns: failure }
      drive_distance: { returns: running, ticks: 2, then: success }
      turn_by: { returns: success }
    expect:
      status: success
      # Each side runs 2 ticks and succeeds on the 3rd, its corner turns in that tick and the
      # next side starts in it too: sides span ticks 1–3, 3–5, 5–7, 7–9.
      ticks: 9
      ticked: { side: 12, corner: 4 }

  - name: contact_stops_the_square_and_halts_the_running_side
    substitute:
      bumper_pressed: { returns: failure, ticks: 3, then: success }
      drive_distance: { returns: running }
    expect:
      status: failure
      ticks: 4
      halted: { side: 1 }
