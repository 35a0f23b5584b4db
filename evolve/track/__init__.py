"""Track models: support dynamic stiffness, rail material law, frequency-domain receptances."""
