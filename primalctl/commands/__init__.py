"""Thin CLI commands: parse options, call one library function, print the result."""
