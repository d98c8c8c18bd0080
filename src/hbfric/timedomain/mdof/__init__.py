"""The exact time domain of multi-DOF structures with several friction contacts.

- :mod:`.ivp`: the independent ``solve_ivp`` path (:func:`~.ivp.simulate_structure_ivp`),
  the cross-check of the closed-form phases; imported on first use (it needs
  ``scipy.integrate``).
"""
