"""Assignment of defenders to attackers (SPEC 11.2-11.3): predicted interception, the
Hungarian solver, and the assignment methods with their hysteresis."""
