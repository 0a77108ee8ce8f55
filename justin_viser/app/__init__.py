"""The browser app: Rollin' Justin in viser, driven through the headless ``Simulation`` in a worker process."""
