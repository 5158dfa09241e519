"""The command's exit statuses (light: ``baloco --help`` imports only this of the commands' code)."""

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_NOT_BALANCED = 3
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE: what a shell reports for a writer whose reader left
