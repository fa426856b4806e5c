from twin.front.cli import entry

entry()
