// Skybox fragment shader: unproject the pixel and look the direction up (EXERCISE.md).
precision highp float;

uniform mat4 uProjectionMatrix;    // declared by the exercise, unused
uniform mat4 uModelSkyboxMatrix;   // declared by the exercise, unused
uniform mat4 uViewMatrix;          // declared by the exercise, unused
uniform mat4 uProjectionViewInvMatrix;
uniform samplerCube uSamplerSkybox;

varying vec4 v_position;

void main() {
    vec4 t = uProjectionViewInvMatrix * v_position;
    gl_FragColor = textureCube(uSamplerSkybox, normalize(t.xyz / t.w));
}
