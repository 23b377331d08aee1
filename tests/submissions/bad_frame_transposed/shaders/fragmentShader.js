export default /*glsl*/`
  precision highp float;
  uniform vec4 uCameraPos;             // never set by the framework: (0,0,0,0), the eye-space camera
  uniform sampler2D uSamplerTexture;   // base colour, unit 0
  uniform sampler2D uSamplerNormalMap; // tangent-space normal map, unit 1
  uniform samplerCube uSamplerEnvMap;  // environment cube map, unit 2
  uniform mat4 uViewSkyboxMatrix;      // the skybox's view matrix itself (not its inverse)

  varying vec4 world_normal;
  varying vec4 world_pos;
  varying vec4 world_light;
  varying vec4 color;
  varying vec2 texCoord;
  varying vec4 world_tang;
  varying vec4 world_bitang;


  // ======== TASK 1a) ========
  // The course solution, written from EXERCISE.md ("The course's solution, in words") into the
  // course's own layout: the template outside the regions, the solution inside them.
  vec2 computeDiffuseSpecIntens(in vec3 position, in vec3 normal, in vec3 cameraPos, in vec3 lightPos)
  {
    vec3 N = normalize(normal);
    vec3 L = normalize(lightPos - position);
    vec3 V = normalize(cameraPos - position);
    vec3 R = reflect(-L, N);
    float diffuse = clamp(dot(N, L), 0.0, 1.0);
    float specular = pow(clamp(dot(R, V), 0.0, 1.0), 50.0);
    return vec2(diffuse, specular);
  }
  // ====== END TASK 1a) ======


  void main(void) {
    float ambient=0.3;
    float diffuse=0.9;
    float specular=0.5;


    // ======== TASK 2b) ========
    vec4 txtColor = texture2D(uSamplerTexture, texCoord);
    // ======== END TASK 2b) ========


    // ======== TASK 3a) ========
    vec3 N = normalize(world_normal.xyz);
    vec3 T = normalize(world_tang.xyz);
    vec3 B = normalize(world_bitang.xyz);
    vec3 nm = normalize(2.0 * texture2D(uSamplerNormalMap, texCoord).xyz - 1.0);
    mat3 TBN = mat3(T, B, N);
    vec3 normal = normalize(nm * TBN);
    // ======== END TASK 3a) ========


    // Phong model
    vec2 diffuseIntensitySpec = computeDiffuseSpecIntens(world_pos.xyz, normal, uCameraPos.xyz, world_light.xyz);
    vec4 vColor = txtColor*(diffuseIntensitySpec.x * diffuse + diffuseIntensitySpec.y * specular + ambient);
    vColor[3] = 1.0;


    // ======== TASK 4a) ========
    vec3 V = normalize(uCameraPos.xyz - world_pos.xyz);
    float k = 1.0 - clamp(dot(V, normal), 0.0, 1.0);
    vec3 r = reflect(normalize(world_pos.xyz - uCameraPos.xyz), normal);
    r = (uViewSkyboxMatrix * vec4(r, 0.0)).xyz;
    vec4 colReflected = textureCube(uSamplerEnvMap, r) * k;
    // ======== END TASK 4a) ========


    gl_FragColor = vColor + 0.8 * colReflected;
  }
  `;
