"""The applications above the physics: the ``auh hydro`` CLI, the report, the plots, the convergence study."""
