"""The version of selfcause: written into every file it makes that says which version made it."""

__version__ = "0.1.0"
