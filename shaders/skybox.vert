// Skybox vertex shader: a full-screen strip at depth 1 (EXERCISE.md).
attribute vec4 aPosition;
varying vec4 v_position;

void main() {
    v_position = aPosition;
    gl_Position = aPosition;
    gl_Position.z = 1.0;
}
