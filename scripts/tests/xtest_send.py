#!/usr/bin/env python3
"""Real X input for js.host_window (stdlib only: ctypes on libX11 and libXtst): moves the
pointer to (X, Y) on the root window, then presses and releases KEY, REPEAT times, PERIOD
seconds apart, on $DISPLAY. Usage: xtest_send.py X Y KEY [REPEAT [PERIOD]]"""
import ctypes
import ctypes.util
import sys
import time


def main():
    x, y, key = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    repeat = int(sys.argv[4]) if len(sys.argv) > 4 else 1
    period = float(sys.argv[5]) if len(sys.argv) > 5 else 0.3
    x11 = ctypes.CDLL(ctypes.util.find_library("X11") or "libX11.so.6")
    xtst = ctypes.CDLL(ctypes.util.find_library("Xtst") or "libXtst.so.6")
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XStringToKeysym.restype = ctypes.c_ulong
    x11.XStringToKeysym.argtypes = [ctypes.c_char_p]
    x11.XKeysymToKeycode.restype = ctypes.c_ubyte
    x11.XKeysymToKeycode.argtypes = [ctypes.c_void_p, ctypes.c_ulong]
    x11.XFlush.argtypes = [ctypes.c_void_p]
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    xtst.XTestFakeKeyEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
    xtst.XTestFakeMotionEvent.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                                          ctypes.c_ulong]
    dpy = x11.XOpenDisplay(None)
    if not dpy:
        sys.exit("xtest_send: cannot open the display")
    code = x11.XKeysymToKeycode(dpy, x11.XStringToKeysym(key.encode()))
    if not code:
        sys.exit("xtest_send: no keycode for %r" % key)
    for i in range(repeat):
        xtst.XTestFakeMotionEvent(dpy, -1, x + i % 2, y, 0)
        xtst.XTestFakeKeyEvent(dpy, code, 1, 0)
        xtst.XTestFakeKeyEvent(dpy, code, 0, 0)
        x11.XFlush(dpy)
        time.sleep(period)
    x11.XCloseDisplay(dpy)


if __name__ == "__main__":
    main()
