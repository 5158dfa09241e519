"""Receding-horizon control in closed loop with a simulated, pushed robot."""
