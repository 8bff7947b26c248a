from mvsim.app import run_app

run_app()
