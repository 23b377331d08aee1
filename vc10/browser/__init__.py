"""Chromium's WebGL as a renderer and an oracle: ``chromium`` drives vc10's page ``render.js``
through Playwright (imported only by the commands that use it)."""
