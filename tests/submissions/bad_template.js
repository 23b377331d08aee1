// fragmentShader.js (vc10 test corpus)
export default /*glsl*/`
// The exercise's starting point: every task at its default (EXERCISE.md, "The four tasks").
precision highp float;

varying vec4 world_normal;
varying vec4 world_pos;
varying vec4 world_light;
varying vec4 world_tang;
varying vec4 world_bitang;
varying vec4 color;
varying vec2 texCoord;

uniform vec4 uCameraPos;
uniform sampler2D uSamplerTexture;
uniform sampler2D uSamplerNormalMap;
uniform samplerCube uSamplerEnvMap;
uniform mat4 uViewSkyboxMatrix;

// TASK 1: Phong
vec2 computeDiffuseSpecIntens(in vec3 position, in vec3 normal, in vec3 cameraPos, in vec3 lightPos) {
    return vec2(1, 0);
}
// END TASK 1

void main() {
    vec3 position = world_pos.xyz;
    vec3 cameraPos = uCameraPos.xyz;
    vec3 lightPos = world_light.xyz;

    // TASK 2: Texture
    vec4 txtColor = color;
    // END TASK 2

    // TASK 3: Normal mapping
    vec3 normal = normalize(world_normal.xyz);
    // END TASK 3

    vec2 I = computeDiffuseSpecIntens(position, normal, cameraPos, lightPos);
    vec4 vColor = txtColor * (I.x * 0.9 + I.y * 0.5 + 0.3);
    vColor.a = 1.0;

    // TASK 4: Reflection
    vec4 colReflected = vec4(0.0);
    // END TASK 4

    gl_FragColor = vColor + 0.8 * colReflected;
}
`;
