from sernav.cli import main

main()
