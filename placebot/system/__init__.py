"""Process orchestration (layer 6): starting and stopping the daemon and the simulated cell as
subprocesses on loopback Zenoh, and talking to them, for ``placebot demo``, ``placebot
experiment robot`` and ``bench/service.py``.

- :mod:`placebot.system.process`: :class:`PlacebotProcess`, :func:`free_port`, :func:`wait_token`;
- :mod:`placebot.system.cell_client`: :func:`ask_place`, :func:`ground_truth`, :func:`hand_over`,
  :func:`place_handing_over`;
- :mod:`placebot.system.errors`: :class:`CellProcessError`.
"""
