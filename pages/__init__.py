"""The explorer's pages, one module each (files named _*.py are helpers, skipped by Dash)."""
