"""Forward contact dynamics: settings, results, engines, integrators and contact switching."""
