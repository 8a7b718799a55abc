"""Genomes and populations: the types, their checks, their JSON form and their files."""
