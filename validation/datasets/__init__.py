"""validation.datasets: gait datasets — what a sample is, how it is drawn, and on disk."""
