import os

os.environ.setdefault("COLUMNS", "160")  # wide rich tables in CLI tests
