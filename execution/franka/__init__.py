"""The Franka path: an FR3 through franky (the Franka network protocol), as a plant for the executor."""
