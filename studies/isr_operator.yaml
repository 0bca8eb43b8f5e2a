# The ISR mission of section 4.5 over 50 cases: ten seeds times five consent thresholds of
# the operator (the trust a robot needs before the operator plans a path through a gap).
#   hri sweep studies/isr_operator.yaml --out out/isr-operator [--scheduler tcp://host:8786]
name: ISR mission, operator consent threshold
kind: mission
base: ../scenarios/isr.yaml
vary:
  seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  operator.consent_threshold: [0.4, 0.5, 0.6, 0.7, 0.8]
timeout: 60
