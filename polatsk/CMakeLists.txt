# polatsk: see polatsk/README.md
