# Subtrees shared by the example missions.
trees:
  visit:
    description: Spend `seconds` at the next place, then count it in `counter`.
    params:
      counter: ~          # required: the key that counts visits
      seconds: 1.0
    body:
      sequence:
        - wait: "{seconds}"
        - action: increment
          with: { key: "{counter}" }
  dock:
    description: Dock, as long as some energy is left.
    params:
      energy: ~           # required: the energy left
    body:
      reactive_sequence:
        - check: "energy > 0"          # re-checked at every tick
        - sequence:
            - name: approach
              wait: 1.0
            - name: latch
              action: set
              with: { key: docked, value: true }
