"""Code generation: gain headers (structured realization), the design table, plant files."""
