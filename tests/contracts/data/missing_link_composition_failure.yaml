# Without the consumer's promise the composite cannot guarantee an answer.
check: composition_refines
c1: {assumptions: "true", guarantees: "F req"}
c2: {assumptions: "G !req", guarantees: "G (req -> F ans)"}
target: {assumptions: "true", guarantees: "F ans"}
