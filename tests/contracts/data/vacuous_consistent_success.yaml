# A consistent contract: some behaviour meets the assumptions and the promise.
check: consistent
c1: {assumptions: "G F req", guarantees: "G (req -> X ack)"}
