"""The lesson: the paper's story in steps, for the /lesson page and as one standalone HTML file."""
