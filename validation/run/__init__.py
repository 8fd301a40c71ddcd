"""validation.run: one encounter — its scenario, the closed loop, what came of it."""
