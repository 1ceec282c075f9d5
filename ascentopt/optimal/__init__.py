"""The optimal ascent: the collocation NLP, Ipopt, re-integration and mesh refinement."""
