from graspcert.cli import main

raise SystemExit(main())
