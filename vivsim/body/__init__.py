"""The body: the spring-mounted cylinder (`spring`) or a prescribed motion (`motion`)
behind one protocol (vivsim.body.base.Body), chosen by the `structure` section from the
registry (vivsim.body.registry); its keys are vivsim.body.parameters'."""
