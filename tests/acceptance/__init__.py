"""The acceptance suite: the installed ``ltlreact`` run as a user runs it (README.md here)."""
