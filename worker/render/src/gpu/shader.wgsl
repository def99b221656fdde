// Lambert shading with an ambient term. Vertices arrive in world space; colours are linear.

struct Globals {
    clip_from_world: mat4x4<f32>,
    // xyz: unit direction toward the key light, in the world.
    toward_key_world: vec4<f32>,
    // rgb: linear key light intensity.
    key_rgb: vec4<f32>,
    // rgb: linear ambient intensity; w: 1 when the shader must encode sRGB itself.
    ambient_rgb_encode: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

struct VertexInput {
    @location(0) position_world: vec3<f32>,
    @location(1) normal_world: vec3<f32>,
    @location(2) color: vec4<f32>,
};

struct VertexOutput {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal_world: vec3<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_main(input: VertexInput) -> VertexOutput {
    var output: VertexOutput;
    output.clip = globals.clip_from_world * vec4<f32>(input.position_world, 1.0);
    output.normal_world = input.normal_world;
    output.color = input.color;
    return output;
}

fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let low = c * 12.92;
    let high = 1.055 * pow(c, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(high, low, c <= vec3<f32>(0.0031308));
}

@fragment
fn fs_main(input: VertexOutput) -> @location(0) vec4<f32> {
    let n = normalize(input.normal_world);
    let lambert = max(dot(n, globals.toward_key_world.xyz), 0.0);
    let light = globals.ambient_rgb_encode.rgb + globals.key_rgb.rgb * lambert;
    var rgb = clamp(input.color.rgb * light, vec3<f32>(0.0), vec3<f32>(1.0));
    if globals.ambient_rgb_encode.w > 0.5 {
        rgb = linear_to_srgb(rgb);
    }
    return vec4<f32>(rgb, input.color.a);
}
