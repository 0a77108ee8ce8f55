"""``python app.py [--host HOST] [--port PORT]``: the app from a checkout; installed, ``justin-viser`` does the same."""

from justin_viser.app.main import main

if __name__ == "__main__":
    main()
