"""The Python tools of delassus: fc (frictional-contact problems and solver studies), sb (split-bottom analysis)."""
