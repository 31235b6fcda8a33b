# Command-line tools (one source file per tool).
