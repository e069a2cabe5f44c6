"""The verifier: acceptance of honest runs, the invariants one by one (header, sensor,
static world, follow, ground truth), the mutation, faulty-producer and malformed-input
suites, its world model and exact geometry."""
